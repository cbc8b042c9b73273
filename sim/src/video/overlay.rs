//! What a frame shows beyond the robot, drawn into MuJoCo's scene as decoration geoms (so the
//! offscreen renderer and the viewer draw the same): per loaded contact the measured force as an
//! arrow at its centre of pressure, the CoM and its reference (and their floor projections), the
//! measured ZMP (the floor's total CoP) and the ZMP reference of a walk, the support polygon, the
//! walk's next footstep targets, and a line of text (time, active contacts).

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_visualization::MjvScene;

use crate::observe::{Footprint, FrameInfo};
use crate::plant::{Plant, FORCE_FLOOR};

/// Arrow length per robot weight of force (m/weight).
const FORCE_SCALE: f64 = 0.6;
/// Height of the floor marks above the floor (m), against z-fighting.
const LIFT: f64 = 0.003;

/// Colours (RGBA).
const FORCE: [f32; 4] = [0.1, 0.8, 0.2, 0.9];
const COM: [f32; 4] = [0.9, 0.1, 0.1, 1.0];
const COM_REF: [f32; 4] = [0.2, 0.4, 1.0, 0.6];
const ZMP: [f32; 4] = [1.0, 0.85, 0.0, 1.0];
const ZMP_REF: [f32; 4] = [1.0, 0.45, 0.0, 1.0];
const SUPPORT: [f32; 4] = [0.1, 0.7, 0.9, 1.0];
const STEP: [[f32; 4]; 2] = [[0.2, 0.3, 1.0, 1.0], [0.9, 0.2, 0.6, 1.0]];
const PUSH: [f32; 4] = [1.0, 0.1, 0.1, 1.0];
/// Arrow length per newton of an external push (m/N), drawn ending at the pushed body.
const PUSH_SCALE: f64 = 0.002;

/// The overlay of one frame, in world coordinates.
#[derive(Clone, Debug, Default)]
pub struct Overlay {
    /// Measured contact forces: (application point, tip) per loaded contact.
    pub forces: Vec<([f64; 3], [f64; 3])>,
    /// External pushes (scenario pushes, the viewer's mouse): (tail, body origin) per body.
    pub pushes: Vec<([f64; 3], [f64; 3])>,
    /// CoM and its reference (m).
    pub com: [f64; 3],
    /// CoM reference (m).
    pub com_ref: [f64; 3],
    /// Measured ZMP on the floor (x, y); `None` without floor force.
    pub zmp: Option<[f64; 2]>,
    /// ZMP reference of a walk (x, y).
    pub zmp_ref: Option<[f64; 2]>,
    /// Support polygon (x, y), counter-clockwise.
    pub support: Vec<[f64; 2]>,
    /// Upcoming footstep targets: outline (x, y) and the contact (for its colour).
    pub steps: Vec<(Vec<[f64; 2]>, usize)>,
    /// The text line (ASCII).
    pub text: String,
}

impl Overlay {
    /// The overlay of the frame `info` from the plant's measurement; `footprints` are the walk's
    /// planned steps (those still to land are drawn, at most `ahead` of them); `weight` scales
    /// the force arrows.
    pub fn measure(
        info: &FrameInfo,
        plant: &Plant,
        footprints: &[Footprint],
        weight: f64,
        ahead: usize,
    ) -> Self {
        let sensors = plant.sense();
        let scene = plant.scene();
        let table = |f: usize| scene.table.as_ref().is_some_and(|t| t.is_table_foot(f));
        let mut forces = Vec::new();
        let mut corners = Vec::new();
        for (f, s) in sensors.feet.iter().enumerate() {
            let loaded = s.measured.iter().map(|x| x * x).sum::<f64>().sqrt() > FORCE_FLOOR;
            if !loaded {
                continue;
            }
            // At the CoP on the floor, else (table, pads) at the contact frame's origin.
            let at = if s.cop_world[0].is_finite() {
                [s.cop_world[0], s.cop_world[1], LIFT]
            } else {
                s.sole
            };
            let k = FORCE_SCALE / weight.max(1.0);
            let tip = [
                at[0] + k * s.measured[0],
                at[1] + k * s.measured[1],
                at[2] + k * s.measured[2],
            ];
            forces.push((at, tip));
            if s.normal > FORCE_FLOOR && !table(f) && !scene.feet[f].self_contact {
                let (rot, o) = plant.sole(f);
                for p in &scene.feet[f].polygon {
                    let w = rot * nalgebra::Vector3::new(p[0], p[1], 0.0) + o;
                    corners.push([w.x, w.y]);
                }
            }
        }
        let steps = footprints
            .iter()
            .filter(|s| s.t > info.t)
            .take(ahead)
            .map(|s| {
                let (c, si) = (s.pose.yaw.cos(), s.pose.yaw.sin());
                let outline = scene.feet[s.contact]
                    .polygon
                    .iter()
                    .map(|p| {
                        [
                            s.pose.x + c * p[0] - si * p[1],
                            s.pose.y + si * p[0] + c * p[1],
                        ]
                    })
                    .collect();
                (outline, s.contact)
            })
            .collect();
        let active: Vec<&str> = info
            .names
            .iter()
            .zip(info.active)
            .filter(|(_, a)| **a)
            .map(|(n, _)| n.as_str())
            .collect();
        let mut text = format!(
            "t = {:5.2} s   contacts: {}",
            info.t,
            if active.is_empty() {
                "none".to_string()
            } else {
                active.join(", ")
            }
        );
        if info.failed {
            text.push_str("   [solver failure: safe command]");
        }
        let data = plant.data();
        let pushes = data
            .xfrc_applied()
            .iter()
            .zip(data.xpos())
            .filter(|(f, _)| f[..3].iter().any(|x| *x != 0.0))
            .map(|(f, p)| {
                let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
                // A fixed-length arrow above 150 N keeps big pushes in the picture.
                let k = PUSH_SCALE * n.min(150.0) / n;
                ([p[0] - k * f[0], p[1] - k * f[1], p[2] - k * f[2]], *p)
            })
            .collect();
        Overlay {
            forces,
            pushes,
            com: info.com,
            com_ref: info.com_ref,
            zmp: sensors.cop_total[0]
                .is_finite()
                .then_some(sensors.cop_total),
            zmp_ref: info.walk.map(|w| w.zmp_ref),
            support: wbc_gait::polygon::convex_hull(&corners),
            steps,
            text: ascii(&text),
        }
    }

    /// Appends the overlay's geoms to `scene`, as many as fit (it stops at a full scene).
    pub fn draw(&self, scene: &mut MjvScene) {
        let mut d = Drawer { scene };
        for (from, to) in &self.forces {
            d.connector(MjtGeom::mjGEOM_ARROW, 0.012, *from, *to, FORCE);
        }
        for (from, to) in &self.pushes {
            d.connector(MjtGeom::mjGEOM_ARROW, 0.02, *from, *to, PUSH);
        }
        let ground = |p: [f64; 3]| [p[0], p[1], LIFT];
        d.sphere(self.com, 0.035, COM);
        d.sphere(self.com_ref, 0.045, COM_REF);
        d.connector(MjtGeom::mjGEOM_LINE, 2.0, self.com, ground(self.com), COM);
        d.disc(ground(self.com), 0.025, COM);
        d.disc(ground(self.com_ref), 0.03, COM_REF);
        if let Some(z) = self.zmp {
            d.disc([z[0], z[1], 2.0 * LIFT], 0.02, ZMP);
        }
        if let Some(z) = self.zmp_ref {
            d.disc([z[0], z[1], 2.0 * LIFT], 0.015, ZMP_REF);
        }
        d.outline(&self.support, 3.0, SUPPORT);
        for (outline, contact) in &self.steps {
            d.outline(outline, 2.0, STEP[contact % 2]);
        }
    }
}

/// MuJoCo's overlay font has ASCII glyphs only (a wider byte would stop the renderer).
fn ascii(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii() && c != '\u{7f}' {
                c
            } else {
                '?'
            }
        })
        .collect()
}

/// Pixels per character of MuJoCo's normal font at the 150 % scale the renderer loads (measured
/// on a frame: 74 characters over 640 px).
pub const CHAR_WIDTH_PX: u32 = 9;

/// `text` broken into lines of at most `max` characters, at the `", "` between two contact
/// names or the `"   "` between two fields, continuation lines indented; a single word longer
/// than `max` stays whole (MuJoCo clips it).
pub fn wrap(text: &str, max: usize) -> String {
    let max = max.max(8);
    let mut out = String::new();
    let mut line = 0;
    // Pieces that end with their separator, so the joins stay where they were.
    let mut rest = text;
    while !rest.is_empty() {
        let cut = [", ", "   "]
            .iter()
            .filter_map(|sep| rest.find(sep).map(|i| i + sep.len()))
            .min()
            .unwrap_or(rest.len());
        let (piece, tail) = rest.split_at(cut);
        if line > 0 && line + piece.trim_end().len() > max {
            out.truncate(out.trim_end().len());
            out.push_str("\n    ");
            line = 4;
        }
        out.push_str(piece);
        line += piece.len();
        rest = tail;
    }
    out
}

/// Adds decoration geoms to a scene.
struct Drawer<'s> {
    scene: &'s mut MjvScene,
}

impl Drawer<'_> {
    fn geom(
        &mut self,
        kind: MjtGeom,
        size: [f64; 3],
        pos: [f64; 3],
        rgba: [f32; 4],
    ) -> Option<&mut MjvGeom> {
        // SAFETY: a decoration geom with no material or texture (`mjv_initGeom` leaves both at
        // -1) and no flex or skin: no index into the context's or the scene's arrays.
        unsafe {
            self.scene
                .try_create_geom(kind, Some(size), Some(pos), None, Some(rgba))
                .ok()
        }
    }

    fn sphere(&mut self, p: [f64; 3], r: f64, rgba: [f32; 4]) {
        self.geom(MjtGeom::mjGEOM_SPHERE, [r; 3], p, rgba);
    }

    fn disc(&mut self, p: [f64; 3], r: f64, rgba: [f32; 4]) {
        self.geom(MjtGeom::mjGEOM_CYLINDER, [r, r, 0.002], p, rgba);
    }

    fn connector(&mut self, kind: MjtGeom, width: f64, a: [f64; 3], b: [f64; 3], rgba: [f32; 4]) {
        let length = (0..3).map(|i| (b[i] - a[i]).powi(2)).sum::<f64>().sqrt();
        if length < 1e-6 {
            return;
        }
        if let Some(g) = self.geom(kind, [width; 3], a, rgba) {
            g.connect(width, a, b);
        }
    }

    fn outline(&mut self, polygon: &[[f64; 2]], px: f64, rgba: [f32; 4]) {
        let n = polygon.len();
        if n < 2 {
            return;
        }
        for i in 0..n {
            let (p, q) = (polygon[i], polygon[(i + 1) % n]);
            self.connector(
                MjtGeom::mjGEOM_LINE,
                px,
                [p[0], p[1], 2.0 * LIFT],
                [q[0], q[1], 2.0 * LIFT],
                rgba,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::wrap;

    #[test]
    fn long_text_lines_wrap_between_names() {
        let t = "t =  4.07 s   contacts: left_foot, right_foot, left_thigh_on_calf, right_thigh_on_calf";
        let w = wrap(t, 40);
        assert_eq!(
            w,
            "t =  4.07 s   contacts: left_foot,\n    right_foot, left_thigh_on_calf,\n    right_thigh_on_calf"
        );
        assert!(w.lines().all(|l| l.len() <= 40), "{w}");
        assert_eq!(
            wrap("t =  1.00 s   contacts: left_foot", 80),
            "t =  1.00 s   contacts: left_foot"
        );
    }
}
