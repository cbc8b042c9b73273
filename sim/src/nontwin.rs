//! The non-twin MJCF plants of `examples/plants/` (`wbc-sim write-plant`): the robot of a
//! compiled program written as a self-contained MJCF file that differs from the URDF scene the
//! way real robot models do. The differences are listed in [`Differences`] and at the top of
//! every file written.
//!
//! Geometry is primitives only: per body a capsule along each segment to a child's origin
//! (shortened at both ends, so that a standing robot's shins stay off the floor), the soles as a
//! smaller box (TALOS) or four small spheres (G1) than the program's sole rectangle. Bodies sit
//! at their URDF link frames (MuJoCo's convention, as its URDF import does), so that any MJCF
//! exported from the same URDF matches the same way. Inertias are the URDF's, the fixed links
//! (soles, sensors) merged into their moving parent, except where [`Differences`] says.

use std::fmt::Write;

use wbc_runtime::program::Program;
use wbc_runtime::spatial::{Se3, V3};

use crate::mjcf::link_placement;
use crate::scene::{contact_plane_z, contact_polygon};

/// How a written plant differs from the controller's model.
#[derive(Clone, Debug)]
pub struct Differences {
    /// Model name.
    pub name: String,
    /// Armature per joint, by name prefix (first match; kg m²).
    pub armature: Vec<(String, f64)>,
    /// Viscous damping by name prefix (N m s/rad).
    pub damping: Vec<(String, f64)>,
    /// Coulomb friction (`frictionloss`) by name prefix (N m).
    pub frictionloss: Vec<(String, f64)>,
    /// Links made heavier: name and factor on mass and inertia.
    pub heavier: Vec<(String, f64)>,
    /// Sole: a box smaller than the program's rectangle by `sole_margin` on every side, else
    /// four spheres of radius `sphere` at the corners of that smaller rectangle.
    pub sole_box: bool,
    /// Inset of the sole geometry from the program's rectangle (m).
    pub sole_margin: f64,
    /// Sphere radius of sphere soles (m).
    pub sphere: f64,
    /// Capsule radius of the links (m).
    pub capsule: f64,
    /// Passive backpack: the link it hangs on, its offset (m), mass (kg), box half-sizes (m),
    /// hinge stiffness (N m/rad) and damping (N m s/rad) about the link's y axis.
    pub backpack: (String, [f64; 3], f64, [f64; 3], f64, f64),
    /// Contact friction of every geom.
    pub friction: f64,
}

impl Differences {
    /// The TALOS plant's differences.
    pub fn talos() -> Self {
        Self {
            name: "talos_nontwin".into(),
            armature: vec![
                ("leg_".into(), 0.08),
                ("torso_".into(), 0.05),
                ("arm_".into(), 0.03),
                ("".into(), 0.01),
            ],
            damping: vec![("leg_".into(), 0.5), ("".into(), 0.3)],
            frictionloss: vec![("leg_".into(), 1.0), ("".into(), 0.5)],
            heavier: vec![
                ("torso_2_link".into(), 1.03),
                ("leg_left_4_link".into(), 1.04),
                ("leg_right_4_link".into(), 1.04),
            ],
            sole_box: true,
            sole_margin: 0.01,
            sphere: 0.0,
            capsule: 0.04,
            backpack: (
                "torso_2_link".into(),
                [-0.15, 0.0, 0.05],
                1.0,
                [0.05, 0.12, 0.1],
                3000.0,
                20.0,
            ),
            friction: 1.0,
        }
    }

    /// The G1 plant's differences.
    pub fn g1() -> Self {
        Self {
            name: "g1_nontwin".into(),
            armature: vec![
                ("left_hip".into(), 0.03),
                ("right_hip".into(), 0.03),
                ("left_knee".into(), 0.03),
                ("right_knee".into(), 0.03),
                ("left_ankle".into(), 0.02),
                ("right_ankle".into(), 0.02),
                ("waist".into(), 0.02),
                ("".into(), 0.01),
            ],
            damping: vec![
                ("left_".into(), 0.2),
                ("right_".into(), 0.2),
                ("".into(), 0.2),
            ],
            frictionloss: vec![
                ("left_hip".into(), 0.3),
                ("right_hip".into(), 0.3),
                ("left_knee".into(), 0.3),
                ("right_knee".into(), 0.3),
                ("left_ankle".into(), 0.3),
                ("right_ankle".into(), 0.3),
                ("".into(), 0.1),
            ],
            heavier: vec![
                ("torso_link".into(), 1.03),
                ("left_knee_link".into(), 1.04),
                ("right_knee_link".into(), 1.04),
            ],
            sole_box: false,
            sole_margin: 0.005,
            sphere: 0.01,
            capsule: 0.025,
            backpack: (
                "torso_link".into(),
                [-0.08, 0.0, 0.1],
                0.3,
                [0.03, 0.08, 0.06],
                300.0,
                2.0,
            ),
            friction: 1.0,
        }
    }

    /// The same geometry with every dynamic difference removed (no armature, damping, friction,
    /// heavier link or backpack; the soles at the program's rectangle): a check of the writer,
    /// whose plant must behave like the URDF scene.
    pub fn twin(mut self) -> Self {
        self.name = self.name.replace("nontwin", "twin");
        self.armature.clear();
        self.damping.clear();
        self.frictionloss.clear();
        self.heavier.clear();
        self.sole_margin = 0.0;
        self.backpack.0.clear();
        self
    }

    /// The same plant with the soles back at the program's rectangle: isolates what the smaller
    /// soles do from the other differences (a diagnostic, not one of the committed files).
    pub fn full_soles(mut self) -> Self {
        self.name.push_str("_full_soles");
        self.sole_margin = 0.0;
        self
    }

    fn by_prefix(table: &[(String, f64)], name: &str) -> f64 {
        table
            .iter()
            .find(|(p, _)| name.starts_with(p.as_str()))
            .map_or(0.0, |(_, v)| *v)
    }

    fn header(&self) -> String {
        let list = |t: &[(String, f64)]| {
            t.iter()
                .map(|(p, v)| {
                    if p.is_empty() {
                        format!("others {v}")
                    } else {
                        format!("{p}* {v}")
                    }
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let (link, off, m, half, k, d) = &self.backpack;
        format!(
            "  Differences from the URDF scene of the controller's model:\n\
             \x20 * joint armature (kg m²): {}\n\
             \x20 * joint viscous damping (N m s/rad): {}\n\
             \x20 * joint Coulomb friction, frictionloss (N m): {}\n\
             \x20 * heavier links (mass and inertia × factor, CoM unchanged): {}\n\
             \x20 * soles: {}\n\
             \x20 * a passive backpack (body `backpack`, hinge `backpack_hinge` about y) on `{link}`\n\
             \x20   at {off:?} m: {m} kg box ±{half:?} m, stiffness {k} N m/rad, damping {d} N m s/rad;\n\
             \x20   the controller does not know its mass\n\
             \x20 * collision and visuals: capsules (radius {} m) along the segments between joint\n\
             \x20   origins, geom friction {}\n\
             \x20 Every other inertia is the URDF's (fixed links merged into their moving parent).\n",
            list(&self.armature),
            list(&self.damping),
            list(&self.frictionloss),
            self.heavier
                .iter()
                .map(|(n, f)| format!("{n} × {f}"))
                .collect::<Vec<_>>()
                .join(", "),
            if self.sole_box {
                format!(
                    "a box {} m smaller on every side than the program's sole rectangle",
                    self.sole_margin
                )
            } else {
                format!(
                    "four spheres (radius {} m) inset {} m from the program's sole corners",
                    self.sphere, self.sole_margin
                )
            },
            self.capsule,
            self.friction
        )
    }
}

fn v(x: &V3) -> String {
    format!("{:.6} {:.6} {:.6}", x.x, x.y, x.z)
}

fn quat(t: &Se3) -> String {
    let q = t.quaternion();
    format!("{:.9} {:.9} {:.9} {:.9}", q.w, q.i, q.j, q.k)
}

/// The MJCF text of `program`'s robot with the differences `d`; `source` names the task file
/// and the command that wrote it (for the header).
pub fn write_plant(program: &Program, d: &Differences, source: &str) -> String {
    let model = &program.model;
    let n = model.bodies.len();
    let links: Vec<Se3> = (0..n).map(|b| link_placement(model, b)).collect();
    let mut children = vec![Vec::new(); n];
    for (b, body) in model.bodies.iter().enumerate() {
        if let Some(p) = body.parent {
            children[p].push(b);
        }
    }
    // Link frame of each child in its parent's link frame, at zero joint position.
    let rel: Vec<Se3> = (0..n)
        .map(|b| match model.bodies[b].parent {
            Some(p) => links[p]
                .inverse()
                .compose(&model.bodies[b].tree)
                .compose(&links[b]),
            None => Se3::default(),
        })
        .collect();
    // Sole geometry per foot body (in its link frame).
    let mut soles: Vec<Vec<String>> = vec![Vec::new(); n];
    for c in &program.contacts {
        if c.other_frame.is_some() {
            continue;
        }
        let frame = &model.frames[c.frame];
        let place = links[frame.body].inverse().compose(&frame.placement);
        let poly = contact_polygon(&c.model);
        let plane = contact_plane_z(&c.model);
        let (x0, x1) = poly
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[0]), b.max(p[0]))
            });
        let (y0, y1) = poly
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p[1]), b.max(p[1]))
            });
        let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
        let (hx, hy) = (
            (x1 - x0) / 2.0 - d.sole_margin,
            (y1 - y0) / 2.0 - d.sole_margin,
        );
        let g = &mut soles[frame.body];
        if d.sole_box {
            let hz = 0.01;
            let centre = place.act_point(&V3::new(cx, cy, plane + hz));
            g.push(format!(
                "<geom name=\"{}_sole\" type=\"box\" size=\"{hx:.4} {hy:.4} {hz:.4}\" pos=\"{}\" quat=\"{}\" class=\"robot\"/>",
                c.name,
                v(&centre),
                quat(&place)
            ));
        } else {
            let r = d.sphere;
            for (i, (sx, sy)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)]
                .into_iter()
                .enumerate()
            {
                let p = place.act_point(&V3::new(cx + sx * hx, cy + sy * hy, plane + r));
                g.push(format!(
                    "<geom name=\"{}_sole_{i}\" type=\"sphere\" size=\"{r:.4}\" pos=\"{}\" class=\"robot\"/>",
                    c.name,
                    v(&p)
                ));
            }
        }
    }

    let mut out = String::new();
    let _ = writeln!(
        out,
        "<!--\n  {}: a non-twin MuJoCo plant of the robot of {source}.\n  Written by `wbc-sim write-plant` (sim/src/nontwin.rs); regenerate rather than edit.\n\n{}-->",
        d.name,
        d.header()
    );
    let _ = writeln!(out, "<mujoco model=\"{}\">", d.name);
    let _ = writeln!(
        out,
        "  <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\" balanceinertia=\"false\" boundmass=\"0\" boundinertia=\"0\" fusestatic=\"false\"/>"
    );
    let _ = writeln!(
        out,
        "  <option timestep=\"0.0005\" gravity=\"0 0 -9.81\" cone=\"elliptic\" impratio=\"10\"/>"
    );
    let _ = writeln!(
        out,
        "  <default>\n    <default class=\"robot\">\n      <geom contype=\"0\" conaffinity=\"1\" friction=\"{} 0.005 0.0001\" rgba=\"0.7 0.7 0.75 1\"/>\n    </default>\n  </default>",
        d.friction
    );
    let _ = writeln!(out, "  <worldbody>");
    let _ = writeln!(
        out,
        "    <geom name=\"floor\" type=\"plane\" size=\"0 0 0.05\" contype=\"1\" conaffinity=\"1\" friction=\"{} 0.005 0.0001\"/>",
        d.friction
    );
    let mut motors = Vec::new();
    write_body(
        &mut out,
        model,
        d,
        0,
        2,
        &rel,
        &children,
        &soles,
        &mut motors,
    );
    let _ = writeln!(out, "  </worldbody>");
    let _ = writeln!(out, "  <actuator>");
    for m in motors {
        let _ = writeln!(out, "    {m}");
    }
    let _ = writeln!(out, "  </actuator>");
    let _ = writeln!(out, "</mujoco>");
    out
}

#[allow(clippy::too_many_arguments)]
fn write_body(
    out: &mut String,
    model: &wbc_runtime::model::Model,
    d: &Differences,
    b: usize,
    depth: usize,
    rel: &[Se3],
    children: &[Vec<usize>],
    soles: &[Vec<String>],
    motors: &mut Vec<String>,
) {
    let pad = "  ".repeat(depth);
    let body = &model.bodies[b];
    let link = link_placement(model, b);
    let pos = if b == 0 {
        V3::new(0.0, 0.0, 1.0)
    } else {
        rel[b].trans
    };
    let _ = writeln!(
        out,
        "{pad}<body name=\"{}\" pos=\"{}\" quat=\"{}\">",
        body.name,
        v(&pos),
        quat(&rel[b])
    );
    match &body.joint {
        None => {
            let _ = writeln!(out, "{pad}  <freejoint name=\"root\"/>");
        }
        Some(j) => {
            // Our body frame's z is the joint axis; in the link frame it is Rᵀ z.
            let axis = link.rot.transpose() * V3::z();
            let kind = match j.kind {
                wbc_runtime::model::JointKind::Revolute => "hinge",
                wbc_runtime::model::JointKind::Prismatic => "slide",
            };
            let range = if j.limits.lower.is_finite() && j.limits.upper.is_finite() {
                format!(" range=\"{:.6} {:.6}\"", j.limits.lower, j.limits.upper)
            } else {
                String::new()
            };
            let _ = writeln!(
                out,
                "{pad}  <joint name=\"{}\" type=\"{kind}\" axis=\"{}\"{range} armature=\"{}\" damping=\"{}\" frictionloss=\"{}\"/>",
                j.name,
                v(&axis),
                Differences::by_prefix(&d.armature, &j.name),
                Differences::by_prefix(&d.damping, &j.name),
                Differences::by_prefix(&d.frictionloss, &j.name)
            );
            let ctrl = match j.limits.effort {
                Some(e) if e > 0.0 => format!(" ctrlrange=\"{:.3} {e:.3}\"", -e),
                _ => String::new(),
            };
            motors.push(format!(
                "<motor name=\"{0}\" joint=\"{0}\" gear=\"1\"{ctrl}/>",
                j.name
            ));
        }
    }
    // Inertia in the link frame: c_l = Rᵀ (c − t), I_l = Rᵀ I R.
    let inv = link.inverse();
    let factor = d
        .heavier
        .iter()
        .find(|(n, _)| *n == body.name)
        .map_or(1.0, |(_, f)| *f);
    let com = inv.act_point(&body.inertia.com);
    let i = link.rot.transpose() * body.inertia.inertia * link.rot * factor;
    let _ = writeln!(
        out,
        "{pad}  <inertial pos=\"{}\" mass=\"{:.6}\" fullinertia=\"{:.8} {:.8} {:.8} {:.8} {:.8} {:.8}\"/>",
        v(&com),
        body.inertia.mass * factor,
        i[(0, 0)],
        i[(1, 1)],
        i[(2, 2)],
        i[(0, 1)],
        i[(0, 2)],
        i[(1, 2)]
    );
    if soles[b].is_empty() {
        for &c in &children[b] {
            let end = rel[c].trans;
            let len = end.norm();
            if len < 0.02 {
                continue;
            }
            // 15 % off both ends: joints overlap less and shins stay off the floor.
            let a = end * 0.15;
            let e = end * 0.85;
            let _ = writeln!(
                out,
                "{pad}  <geom type=\"capsule\" size=\"{:.4}\" fromto=\"{} {}\" class=\"robot\"/>",
                d.capsule,
                v(&a),
                v(&e)
            );
        }
    } else {
        for g in &soles[b] {
            let _ = writeln!(out, "{pad}  {g}");
        }
    }
    if body.name == d.backpack.0 {
        let (_, off, m, h, k, damp) = &d.backpack;
        let (ix, iy, iz) = (
            m / 3.0 * (h[1] * h[1] + h[2] * h[2]),
            m / 3.0 * (h[0] * h[0] + h[2] * h[2]),
            m / 3.0 * (h[0] * h[0] + h[1] * h[1]),
        );
        let _ = writeln!(
            out,
            "{pad}  <body name=\"backpack\" pos=\"{} {} {}\">\n{pad}    <joint name=\"backpack_hinge\" type=\"hinge\" axis=\"0 1 0\" stiffness=\"{k}\" damping=\"{damp}\" range=\"-0.3 0.3\"/>\n{pad}    <inertial pos=\"0 0 0\" mass=\"{m}\" diaginertia=\"{ix:.6} {iy:.6} {iz:.6}\"/>\n{pad}    <geom type=\"box\" size=\"{} {} {}\" contype=\"0\" conaffinity=\"0\" rgba=\"0.2 0.3 0.6 1\"/>\n{pad}  </body>",
            off[0], off[1], off[2], h[0], h[1], h[2]
        );
    }
    for &c in &children[b] {
        write_body(out, model, d, c, depth + 1, rel, children, soles, motors);
    }
    let _ = writeln!(out, "{pad}</body>");
}
