//! URDF → MuJoCo model through MuJoCo's own URDF parser and the MjSpec API.
//!
//! The URDF text is prepared before MuJoCo parses it:
//!
//! * every `<mesh filename>` (`package://pkg/…`, `package:///pkg/…`, `file://…`, or relative to
//!   the URDF folder) is resolved to an existing file and replaced by a placeholder whose stem is
//!   unique per file (MuJoCo names a mesh after its file stem and silently reuses the first mesh of
//!   a given stem — TALOS has two `base_link_collision.STL`); after parsing, each mesh gets its
//!   absolute path back;
//! * without [`LoadOptions::meshes`], `<collision>` and `<visual>` elements holding a mesh are
//!   dropped; with it, those whose mesh MuJoCo cannot read (COLLADA `.dae`, as Romeo's and
//!   iCub's) are (their links keep their inertia; a scene gives the soles boxes).
//!
//! After parsing, the compiler is told to keep fixed links as bodies (`fusestatic` off, so frames
//! such as `left_sole_link` stay bodies), to take inertias only from the URDF `<inertial>`
//! elements (`inertiafromgeom` off, `balanceinertia` off unless [`LoadOptions::balance_inertia`],
//! no mass or inertia bounds); then the free
//! joint, the floor and the motors are added and the spec is compiled.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::{MjtInertiaFromGeom, MjtLimited};
use wbc_runtime::model::Root;

/// Name given to the free joint of the root body.
pub const FREE_JOINT: &str = "floating_base";
/// Name of the floor geom.
pub const FLOOR: &str = "floor";

/// Placeholder mesh file names: `<PLACEHOLDER_PREFIX><unique stem>.<ext>`.
const PLACEHOLDER_PREFIX: &str = "wbcmesh-";

/// How [`load_urdf`] builds the MuJoCo model.
#[derive(Clone, Debug)]
pub struct LoadOptions {
    /// Free joint on the root body ([`Root::FreeFlyer`]) or root welded to the world.
    pub root: Root,
    /// Add an infinite floor plane at `z = 0`.
    pub floor: bool,
    /// Add one torque motor per joint (named after it; control and force range ± URDF effort).
    pub motors: bool,
    /// Keep mesh geoms (collision meshes are loaded from disk; slower, needed for contacts).
    pub meshes: bool,
    /// Drop visual geoms (MuJoCo's URDF default).
    pub discard_visual: bool,
    /// Keep the URDF `<dynamics damping friction>` as joint damping and frictionloss (MuJoCo's
    /// import); `false` zeroes both (ideal joints).
    pub joint_damping_friction: bool,
    /// `package://name/…` → folder; `example-robot-data` is resolved by default.
    pub packages: Vec<(String, PathBuf)>,
    /// Write the compiled model as MJCF to this file (for inspection).
    pub save_xml: Option<PathBuf>,
    /// MuJoCo's `balanceinertia`: an inertia whose principal moments break `A + B ≥ C`, which
    /// MuJoCo otherwise refuses (Romeo's URDF has two, in the right arm), is made physical. The
    /// plant's inertia of those links then differs from the URDF's, which the controller uses.
    pub balance_inertia: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            root: Root::FreeFlyer,
            floor: true,
            motors: true,
            meshes: true,
            discard_visual: true,
            joint_damping_friction: true,
            packages: Vec::new(),
            save_xml: None,
            balance_inertia: false,
        }
    }
}

impl LoadOptions {
    /// Dynamics only: free flyer, no floor, no motors, no meshes.
    pub fn dynamics_only() -> Self {
        Self {
            floor: false,
            motors: false,
            meshes: false,
            ..Self::default()
        }
    }
}

/// Why a URDF could not become a MuJoCo model.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The URDF file could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// File path.
        path: PathBuf,
        /// I/O error.
        source: std::io::Error,
    },
    /// A mesh reference could not be resolved to an existing file.
    #[error("mesh `{filename}`: {reason}")]
    Mesh {
        /// The `filename` attribute as written.
        filename: String,
        /// What went wrong.
        reason: String,
    },
    /// MuJoCo rejected the URDF.
    #[error("MuJoCo cannot parse the URDF: {0}")]
    Parse(String),
    /// The URDF has no root link below the world.
    #[error("the parsed model has no root body")]
    NoRoot,
    /// The spec could not be edited (names, actuators).
    #[error("editing the spec failed: {0}")]
    Edit(String),
    /// MuJoCo could not compile the spec.
    #[error("MuJoCo cannot compile the model: {0}")]
    Compile(String),
    /// The MJCF could not be written.
    #[error("cannot save the MJCF: {0}")]
    Save(String),
}

/// Parses and compiles a URDF file into a MuJoCo model.
pub fn load_urdf(path: impl AsRef<Path>, options: &LoadOptions) -> Result<MjModel, LoadError> {
    let mut spec = urdf_spec(path, options)?;
    let model = spec
        .compile()
        .map_err(|e| LoadError::Compile(edit_msg(e)))?;
    if let Some(out) = &options.save_xml {
        save_xml(&spec, out)?;
    }
    Ok(model)
}

/// Parses a URDF file into an uncompiled spec with the free joint, floor and motors added.
pub fn urdf_spec(path: impl AsRef<Path>, options: &LoadOptions) -> Result<MjSpec, LoadError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| LoadError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    urdf_spec_from_str(&text, dir, options)
}

/// Same as [`urdf_spec`] from URDF text; relative mesh paths are resolved against `dir`.
pub fn urdf_spec_from_str(
    urdf: &str,
    dir: &Path,
    options: &LoadOptions,
) -> Result<MjSpec, LoadError> {
    let prepared = prepare_urdf(urdf, dir, options)?;
    let mut spec =
        MjSpec::from_xml_string(&prepared.text).map_err(|e| LoadError::Parse(edit_msg(e)))?;

    // Mesh placeholders → absolute files.
    for mesh in spec.mesh_iter_mut() {
        let file = mesh.file().to_string();
        let name = file.rsplit(['/', '\\']).next().unwrap_or(&file);
        match prepared.meshes.get(name) {
            Some(real) => mesh.set_file(&real.to_string_lossy()),
            None => {
                return Err(LoadError::Mesh {
                    filename: file,
                    reason: "MuJoCo's parser produced a mesh file the loader did not write".into(),
                })
            }
        }
    }
    spec.set_strippath(false);
    spec.compiler_mut().set_meshdir("");

    let compiler = spec.compiler_mut();
    compiler.set_fusestatic(false);
    compiler.set_discardvisual(options.discard_visual);
    compiler.set_inertiafromgeom(MjtInertiaFromGeom::mjINERTIAFROMGEOM_FALSE);
    compiler.set_balanceinertia(options.balance_inertia);
    compiler.set_boundmass(0.0);
    compiler.set_boundinertia(0.0);
    compiler.set_alignfree(false);

    if !options.joint_damping_friction {
        for joint in spec.joint_iter_mut() {
            joint.damping_mut().fill(0.0);
            joint.set_frictionloss(0.0);
        }
    }

    let root_name = spec
        .world_body()
        .body_iter(false)
        .next()
        .map(|b| b.name().to_string())
        .ok_or(LoadError::NoRoot)?;
    if options.root == Root::FreeFlyer {
        let root = spec.body_mut(&root_name).ok_or(LoadError::NoRoot)?;
        root.add_free_joint()
            .set_name(FREE_JOINT)
            .map_err(|e| LoadError::Edit(edit_msg(e)))?;
    }

    if options.floor {
        spec.world_body_mut()
            .add_geom()
            .with_type(MjtGeomBase::mjGEOM_PLANE)
            .with_size([0.0, 0.0, 0.05])
            .set_name(FLOOR)
            .map_err(|e| LoadError::Edit(edit_msg(e)))?;
    }

    if options.motors {
        // Joints in spec order: MuJoCo's joint order is the actuator order.
        let joints: Vec<(String, Option<[f64; 2]>)> = spec
            .joint_iter()
            .filter(|j| matches!(j.type_(), MjtJoint::mjJNT_HINGE | MjtJoint::mjJNT_SLIDE))
            .map(|j| {
                let range = *j.actfrcrange();
                let limited =
                    j.actfrclimited() != MjtLimited::mjLIMITED_FALSE && range[0] < range[1];
                (j.name().to_string(), limited.then_some(range))
            })
            .collect();
        for (name, range) in joints {
            let act = spec.add_actuator();
            act.set_name(&name)
                .map_err(|e| LoadError::Edit(edit_msg(e)))?;
            act.set_to_motor();
            act.set_trntype(MjtTrn::mjTRN_JOINT);
            act.set_target(&name);
            if let Some(r) = range {
                *act.ctrlrange_mut() = r;
                *act.forcerange_mut() = r;
                act.set_ctrllimited(MjtLimited::mjLIMITED_TRUE);
                act.set_forcelimited(MjtLimited::mjLIMITED_TRUE);
            }
        }
    }
    Ok(spec)
}

/// Writes a compiled spec as MJCF (`mj_saveXML`).
pub fn save_xml(spec: &MjSpec, path: impl AsRef<Path>) -> Result<(), LoadError> {
    spec.save_xml(path)
        .map_err(|e| LoadError::Save(edit_msg(e)))
}

fn edit_msg(e: MjEditError) -> String {
    match e {
        MjEditError::ParseFailed(m)
        | MjEditError::CompileFailed(m)
        | MjEditError::SaveFailed(m)
        | MjEditError::OperationFailed(m) => m,
        other => format!("{other:?}"),
    }
}

/// URDF text ready for MuJoCo's parser.
struct Prepared {
    text: String,
    /// Placeholder file name → absolute mesh file.
    meshes: HashMap<String, PathBuf>,
}

fn prepare_urdf(urdf: &str, dir: &Path, options: &LoadOptions) -> Result<Prepared, LoadError> {
    let only_unreadable = options.meshes;
    let t = drop_mesh_elements(urdf, "collision", only_unreadable);
    let mut text = drop_mesh_elements(&t, "visual", only_unreadable);
    if !options.discard_visual {
        // MuJoCo's URDF parser skips `<visual>` unless the file's own `<mujoco><compiler>` says
        // otherwise (the spec's compiler flag is read too late, after parsing).
        if let Some(open) = text.find("<robot") {
            if let Some(end) = text[open..].find('>') {
                let at = open + end + 1;
                text.insert_str(at, r#"<mujoco><compiler discardvisual="false"/></mujoco>"#);
            }
        }
    }
    let mut packages: Vec<(String, PathBuf)> = options.packages.clone();
    // `package://example-robot-data/robots/…`: the package folder is the parent of `robots/`.
    let robots = wbc_compiler::robots::robots_dir();
    packages.push((
        "example-robot-data".into(),
        robots.parent().map_or(robots.clone(), Path::to_path_buf),
    ));

    let mut out = String::with_capacity(text.len());
    let mut meshes: HashMap<String, PathBuf> = HashMap::new();
    let mut by_file: HashMap<PathBuf, String> = HashMap::new();
    let mut rest = text.as_str();
    while let Some(start) = rest.find("<mesh") {
        let tag_end = rest[start..]
            .find('>')
            .map(|e| start + e)
            .unwrap_or(rest.len());
        let tag = &rest[start..tag_end];
        let Some((vstart, vend)) = attribute_span(tag, "filename") else {
            out.push_str(&rest[..tag_end]);
            rest = &rest[tag_end..];
            continue;
        };
        let filename = &tag[vstart..vend];
        let real = resolve_mesh(filename, dir, &packages)?;
        let placeholder = match by_file.get(&real) {
            Some(p) => p.clone(),
            None => {
                let p = placeholder_name(&real, &packages, by_file.len());
                by_file.insert(real.clone(), p.clone());
                meshes.insert(p.clone(), real);
                p
            }
        };
        out.push_str(&rest[..start + vstart]);
        out.push_str(&placeholder);
        rest = &rest[start + vend..];
    }
    out.push_str(rest);
    Ok(Prepared { text: out, meshes })
}

/// Byte range of the value of `name="…"` (or `'…'`) inside a tag.
fn attribute_span(tag: &str, name: &str) -> Option<(usize, usize)> {
    let mut from = 0;
    while let Some(i) = tag[from..].find(name) {
        let at = from + i;
        from = at + name.len();
        let before_ok = at > 0 && tag.as_bytes()[at - 1].is_ascii_whitespace();
        let after = tag[from..].trim_start();
        if !before_ok || !after.starts_with('=') {
            continue;
        }
        let after_eq = after[1..].trim_start();
        let quote = after_eq.chars().next()?;
        if quote != '"' && quote != '\'' {
            return None;
        }
        let vstart = tag.len() - after_eq.len() + 1;
        let vend = vstart + tag[vstart..].find(quote)?;
        return Some((vstart, vend));
    }
    None
}

/// The mesh file a URDF `filename` designates.
fn resolve_mesh(
    filename: &str,
    dir: &Path,
    packages: &[(String, PathBuf)],
) -> Result<PathBuf, LoadError> {
    let err = |reason: String| LoadError::Mesh {
        filename: filename.to_string(),
        reason,
    };
    let path = if let Some(rest) = filename.strip_prefix("package://") {
        let rest = rest.trim_start_matches('/');
        let (pkg, inner) = rest.split_once('/').unwrap_or((rest, ""));
        let root = packages
            .iter()
            .find(|(name, _)| name == pkg)
            .map(|(_, d)| d)
            .ok_or_else(|| {
                err(format!(
                    "unknown package `{pkg}` (add it to LoadOptions::packages)"
                ))
            })?;
        root.join(inner)
    } else if let Some(rest) = filename.strip_prefix("file://") {
        PathBuf::from(rest)
    } else if Path::new(filename).is_absolute() {
        PathBuf::from(filename)
    } else {
        dir.join(filename)
    };
    path.canonicalize()
        .map_err(|e| err(format!("{}: {e}", path.display())))
}

/// A unique, readable placeholder file name for `real`: its path below its package (or its stem),
/// with separators and dots replaced, then the original extension.
fn placeholder_name(real: &Path, packages: &[(String, PathBuf)], index: usize) -> String {
    let rel = packages
        .iter()
        .filter_map(|(_, d)| d.canonicalize().ok())
        .find_map(|d| real.strip_prefix(&d).ok().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from(real.file_name().unwrap_or_default()));
    let ext = real
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    let stem: String = rel
        .with_extension("")
        .to_string_lossy()
        .chars()
        .map(|c| {
            if c == '/' || c == '\\' || c == '.' {
                '-'
            } else {
                c
            }
        })
        .collect();
    // The index keeps stems unique even if two paths flatten to the same text.
    format!("{PLACEHOLDER_PREFIX}{index}-{stem}.{ext}")
}

/// Whether MuJoCo reads the mesh file of an element (STL, OBJ and its MSH; by extension).
fn mujoco_reads_mesh(element: &str) -> bool {
    let Some(at) = element.find("<mesh") else {
        return true;
    };
    let tag = &element[at..];
    let tag = &tag[..tag.find('>').unwrap_or(tag.len())];
    let Some((s, e)) = attribute_span(tag, "filename") else {
        return true;
    };
    let ext = tag[s..e]
        .rsplit('.')
        .next()
        .unwrap_or("")
        .to_ascii_lowercase();
    matches!(ext.as_str(), "stl" | "obj" | "msh")
}

/// Removes every `<kind>…</kind>` element that contains a `<mesh` (with `only_unreadable`, only
/// those whose mesh MuJoCo cannot read).
fn drop_mesh_elements(text: &str, kind: &str, only_unreadable: bool) -> String {
    let open = format!("<{kind}");
    let close = format!("</{kind}>");
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(&open) {
        // `<collision` must not match `<collision_checking` etc.
        let next = rest[start + open.len()..].chars().next();
        if !matches!(next, Some(c) if c.is_whitespace() || c == '>' || c == '/') {
            out.push_str(&rest[..start + open.len()]);
            rest = &rest[start + open.len()..];
            continue;
        }
        let head_end = rest[start..].find('>').map(|e| start + e + 1);
        let self_closing = head_end.is_some_and(|e| rest[..e].ends_with("/>"));
        let end = if self_closing {
            head_end
        } else {
            rest[start..].find(&close).map(|e| start + e + close.len())
        };
        let Some(end) = end else { break };
        out.push_str(&rest[..start]);
        let element = &rest[start..end];
        let drop = element.contains("<mesh") && !(only_unreadable && mujoco_reads_mesh(element));
        if !drop {
            out.push_str(element);
        }
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attribute_span_finds_quoted_values() {
        let tag = r#"<mesh scale="1 1 1" filename = 'a/b.stl'"#;
        let (s, e) = attribute_span(tag, "filename").unwrap();
        assert_eq!(&tag[s..e], "a/b.stl");
        assert!(attribute_span("<mesh xfilename=\"x\"", "filename").is_none());
    }

    #[test]
    fn drops_only_mesh_elements() {
        let t = "<link><collision><geometry><mesh filename=\"a\"/></geometry></collision>\
                 <collision><geometry><sphere radius=\"1\"/></geometry></collision></link>";
        let out = drop_mesh_elements(t, "collision", false);
        assert_eq!(
            out,
            "<link><collision><geometry><sphere radius=\"1\"/></geometry></collision></link>"
        );
    }

    #[test]
    fn keeps_meshes_mujoco_reads() {
        let t = "<collision><geometry><mesh filename=\"a/b.STL\"/></geometry></collision>\
                 <collision><geometry><mesh filename=\"a/c.dae\"/></geometry></collision>";
        let out = drop_mesh_elements(t, "collision", true);
        assert_eq!(
            out,
            "<collision><geometry><mesh filename=\"a/b.STL\"/></geometry></collision>"
        );
    }
}
