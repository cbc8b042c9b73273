//! Name resolution against the model: frames (with did-you-mean from the URDF's link names) and
//! joint patterns (a pattern matching no joint is an error).

use crate::codes;
use wbc_program::model::Model;
use wbc_spec::{did_you_mean, Diagnostic, Diagnostics, Glob, Spanned};

/// Resolves names of one spec against one model, collecting diagnostics.
pub struct Resolver<'m> {
    /// The model names are resolved against.
    pub model: &'m Model,
    joints: Vec<&'m str>,
    frames: Vec<&'m str>,
    /// Diagnostics found so far.
    pub diags: Diagnostics,
}

fn examples(names: &[&str]) -> String {
    let shown: Vec<String> = names.iter().take(3).map(|n| format!("`{n}`")).collect();
    shown.join(", ")
}

impl<'m> Resolver<'m> {
    /// A resolver over `model`'s joint and frame names.
    pub fn new(model: &'m Model) -> Self {
        Resolver {
            model,
            joints: model.joint_names().collect(),
            frames: model.frames.iter().map(|f| f.name.as_str()).collect(),
            diags: Diagnostics::new(),
        }
    }

    /// Joint names in joint order.
    pub fn joint_names(&self) -> &[&'m str] {
        &self.joints
    }

    /// The index of frame `name` (`what` says who uses it), or an error with a did-you-mean.
    pub fn frame(&mut self, name: &Spanned<String>, what: &str) -> Option<usize> {
        if let Some(i) = self.frames.iter().position(|f| *f == name.value) {
            return Some(i);
        }
        let hint = match did_you_mean(&name.value, &self.frames) {
            Some(s) => format!("did you mean `{s}`?"),
            None => format!(
                "frames are the URDF's link names, e.g. {}",
                examples(&self.frames)
            ),
        };
        self.diags.push(
            Diagnostic::error(
                codes::UNKNOWN_FRAME,
                name.span,
                format!("{what}: `{}` is not a link of the URDF", name.value),
            )
            .with_label("unknown frame")
            .with_hint(hint),
        );
        None
    }

    /// Joint indices matched by `glob`, or an error with a did-you-mean when it matches none.
    pub fn glob(&mut self, glob: &Glob, what: &str) -> Vec<usize> {
        let found: Vec<usize> = (0..self.joints.len())
            .filter(|&k| glob.matches(self.joints[k]))
            .collect();
        if found.is_empty() {
            let hint = match did_you_mean(glob.as_str(), &self.joints) {
                Some(s) => format!("did you mean `{s}`?"),
                None => format!(
                    "the URDF's joints are named like {} ({} joints)",
                    examples(&self.joints),
                    self.joints.len()
                ),
            };
            self.diags.push(
                Diagnostic::error(
                    codes::NO_JOINT,
                    glob.span(),
                    format!(
                        "{what}: joint pattern `{}` matches no joint of the URDF",
                        glob.as_str()
                    ),
                )
                .with_label("matches no joint")
                .with_hint(hint),
            );
        }
        found
    }

    /// The sorted union of the joints matched by `globs` (each must match some joint).
    pub fn globs(&mut self, globs: &[Glob], what: &str) -> Vec<usize> {
        let mut all: Vec<usize> = globs.iter().flat_map(|g| self.glob(g, what)).collect();
        all.sort_unstable();
        all.dedup();
        all
    }
}
