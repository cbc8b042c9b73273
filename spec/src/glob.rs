//! Name patterns for joints: `*` matches any run of characters, `?` one character.

use crate::span::{Span, Spanned};
use serde::Serialize;

/// A joint-name pattern written in the spec, with its span.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Glob {
    /// The pattern as written.
    pub pattern: Spanned<String>,
}

impl Glob {
    /// A glob with pattern text `pattern` written at `span`.
    pub fn new(pattern: impl Into<String>, span: Span) -> Self {
        Glob {
            pattern: Spanned::new(pattern.into(), span),
        }
    }

    /// The pattern text.
    pub fn as_str(&self) -> &str {
        &self.pattern.value
    }

    /// Where the pattern is written.
    pub fn span(&self) -> Span {
        self.pattern.span
    }

    /// True if the pattern has no wildcard (it names exactly one joint).
    pub fn is_literal(&self) -> bool {
        !self.as_str().contains(['*', '?'])
    }

    /// True if `name` matches the pattern.
    pub fn matches(&self, name: &str) -> bool {
        glob_match(self.as_str(), name)
    }

    /// The names among `names` that match, in order.
    pub fn filter<'a, I, S>(&self, names: I) -> Vec<&'a str>
    where
        I: IntoIterator<Item = &'a S>,
        S: AsRef<str> + ?Sized + 'a,
    {
        names
            .into_iter()
            .map(AsRef::as_ref)
            .filter(|n| self.matches(n))
            .collect()
    }
}

/// True if `name` matches `pattern` (`*` any run, `?` any single character, else literal).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    let (mut pi, mut ni) = (0, 0);
    // Backtracking point: position after the last `*` and the name position it matched up to.
    let mut star: Option<(usize, usize)> = None;
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some((pi + 1, ni));
            pi += 1;
        } else if let Some((sp, sn)) = star {
            pi = sp;
            ni = sn + 1;
            star = Some((sp, sn + 1));
        } else {
            return false;
        }
    }
    p[pi..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod tests {
    use super::glob_match;

    #[test]
    fn matching() {
        assert!(glob_match("leg_*_joint", "leg_left_1_joint"));
        assert!(glob_match("*", ""));
        assert!(glob_match("arm_?_joint", "arm_1_joint"));
        assert!(!glob_match("arm_?_joint", "arm_12_joint"));
        assert!(glob_match("*knee*", "leg_left_knee_joint"));
        assert!(!glob_match("torso", "torso_1"));
        assert!(glob_match("a*b*c", "axxbyyc"));
        assert!(!glob_match("a*b*c", "axxbyy"));
    }
}
