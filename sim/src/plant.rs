//! The plant of the closed loop: the MuJoCo model of a [`Scene`] and its data, seen through
//! our `(q, v)` convention. It reads out the state, turns joint torques into actuator controls,
//! applies external pushes, steps MuJoCo through the controller period (with the simulator's
//! own motor thermal model), and measures what the run judges: per contact the force, centre of
//! pressure and sole placement, the support polygon, the base height and stray contacts.
//!
//! The scene is the URDF-generated one ([`crate::scene`]) or a user's MJCF ([`crate::mjcf`]);
//! between the command and MuJoCo sits the actuator model ([`crate::actuator`]), evaluated every
//! substep. The controller, the schedule and the recorder only see this module's methods.

use mujoco_rs::prelude::*;
use nalgebra::{Matrix3, Vector3};
use wbc_runtime::program::{ContactProgram, Program};
use wbc_runtime::spatial::V3;
use wbc_runtime::thermal::ThermalModel;

use crate::actuator::{ActuatorSpec, Actuators};
use crate::convention::Convention;
use crate::recorder::FootSample;
use crate::run::RunError;
use crate::scenario::{Push, ScenarioError};
use crate::scene::{polygon_margin, Scene};

/// Measured normal force below which a foot's CoP and friction use are not evaluated (N).
pub const FORCE_FLOOR: f64 = 10.0;

/// The MuJoCo plant of a run.
pub struct Plant<'a> {
    scene: &'a Scene,
    conv: Convention,
    data: MjData<&'a MjModel>,
    /// The program's contacts (the simulated feet, in order).
    contacts: &'a [ContactProgram],
    /// MuJoCo substeps per controller period, and their length (s).
    substeps: usize,
    timestep: f64,
    /// The simulator's motor thermal model, if the program has thermal data.
    heat: Option<ThermalModel>,
    /// External pushes with their MuJoCo body, and the bodies pushed (sorted, unique).
    pushes: Vec<(usize, Push)>,
    pushed: Vec<usize>,
    ctrl: Vec<f64>,
    /// The actuator model, and per our joint its MuJoCo actuator and `gear · gain`.
    actuators: Actuators,
    drive: Vec<(usize, f64)>,
    /// The tick's command: torques and servo targets (our joint order).
    tau_cmd: Vec<f64>,
    q_d: Vec<f64>,
    v_d: Vec<f64>,
    /// Applied joint torques of the last substep (our joint order), for the thermal model.
    applied: Vec<f64>,
    sole_start: Vec<(Matrix3<f64>, Vector3<f64>)>,
}

/// What the plant measures after a controller period (its last substep).
#[derive(Clone, Debug)]
pub struct Sensors<'a> {
    /// Per contact (program order): the measured fields of its sample (`active`, `planned` and
    /// `slip` are left at their defaults).
    pub feet: Vec<FootSample>,
    /// Measured CoP of all floor contacts together, world (x, y); NaN without force.
    pub cop_total: [f64; 2],
    /// Signed distance of `cop_total` to the support polygon's edge (m); NaN without force.
    pub support_margin: f64,
    /// A non-foot geom touches the floor.
    pub non_foot_contact: bool,
    /// A robot geom other than a `[table]` pad touches the table.
    pub table_contact: bool,
    /// The body of the first such geom, if any.
    pub table_intruder: Option<&'a str>,
    /// Base (root body) height (m).
    pub base_height: f64,
}

impl<'a> Plant<'a> {
    /// The plant of `scene` for `program`, at rest in configuration `q0` (the passive joints of
    /// an MJCF plant at the file's `qpos0`), its joints driven through `actuator`; no thermal
    /// model and no pushes yet ([`Plant::enable_thermal`], [`Plant::set_pushes`]).
    pub fn new(
        scene: &'a Scene,
        program: &'a Program,
        q0: &[f64],
        timestep: f64,
        actuator: &ActuatorSpec,
    ) -> Result<Self, RunError> {
        let mj = &scene.model;
        let conv = if scene.mjcf.is_some() {
            Convention::with_passive_joints(&program.model, mj)?
        } else {
            Convention::new(&program.model, mj)?
        };
        let (drive, lower, upper) = drive_map(&conv, program, mj)?;
        let names: Vec<String> = (0..program.model.nj())
            .map(|k| program.model.joint(k).name.clone())
            .collect();
        let actuators = Actuators::new(actuator, &names, timestep, &lower, &upper)?;
        let mut data = MjData::new(mj);
        {
            let mut qpos = mj.qpos0().to_vec();
            conv.qpos_from_q(q0, &mut qpos);
            data.qpos_mut().copy_from_slice(&qpos);
            data.qvel_mut().fill(0.0);
        }
        data.forward();
        let mut plant = Plant {
            scene,
            conv,
            data,
            contacts: &program.contacts,
            substeps: (program.dt / timestep).round() as usize,
            timestep,
            heat: None,
            pushes: Vec::new(),
            pushed: Vec::new(),
            ctrl: vec![0.0; mj.ffi().nu as usize],
            actuators,
            drive,
            tau_cmd: vec![0.0; names.len()],
            q_d: q0[program.model.nq() - names.len()..].to_vec(),
            v_d: vec![0.0; names.len()],
            applied: vec![0.0; program.model.nj()],
            sole_start: Vec::new(),
        };
        plant.sole_start = (0..scene.feet.len()).map(|f| plant.sole(f)).collect();
        Ok(plant)
    }

    /// The judged temperatures: our own copy of the program's motor model, stepped at the
    /// MuJoCo timestep from the applied actuator forces.
    pub fn enable_thermal(&mut self, program: &Program) -> Result<(), RunError> {
        self.heat = match &program.thermal {
            Some(th) => Some(
                ThermalModel::new(th, self.timestep)
                    .map_err(|e| RunError::Program(e.to_string()))?,
            ),
            None => None,
        };
        Ok(())
    }

    /// Resolves the bodies of `pushes` (the root body when a push names none).
    pub fn set_pushes(&mut self, pushes: &[Push]) -> Result<(), RunError> {
        let mj = &self.scene.model;
        let root = self.scene.root_body;
        self.pushes = pushes
            .iter()
            .map(|p| {
                let b = match &p.body {
                    Some(name) => mj.name_to_id(MjtObjBase::mjOBJ_BODY, name).ok_or_else(|| {
                        ScenarioError::Invalid(format!("push on unknown body `{name}`"))
                    })?,
                    None => root,
                };
                Ok((b, p.clone()))
            })
            .collect::<Result<_, ScenarioError>>()?;
        self.pushed = {
            let mut b: Vec<usize> = self.pushes.iter().map(|p| p.0).collect();
            b.sort_unstable();
            b.dedup();
            b
        };
        Ok(())
    }

    /// The scene simulated.
    pub fn scene(&self) -> &'a Scene {
        self.scene
    }

    /// The MuJoCo data, read-only (overlays: pushes in `xfrc_applied`).
    pub fn data(&self) -> &MjData<&'a MjModel> {
        &self.data
    }

    /// The MuJoCo data, for observers ([`crate::observe`]): renderers read it, the viewer's
    /// mouse perturbation writes `xfrc_applied` (pushes overwrite it on their bodies).
    pub fn data_mut(&mut self) -> &mut MjData<&'a MjModel> {
        &mut self.data
    }

    /// MuJoCo substeps per controller period.
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// Sole frame placements (world) at the start: rotation and origin per contact.
    pub fn sole_start(&self) -> &[(Matrix3<f64>, Vector3<f64>)] {
        &self.sole_start
    }

    /// The simulator's thermal model, if the program has thermal data.
    pub fn thermal(&self) -> Option<&ThermalModel> {
        self.heat.as_ref()
    }

    /// Base (root body) height (m).
    pub fn base_height(&self) -> f64 {
        self.data.qpos()[self.conv.base_qpos() + 2]
    }

    /// Every MuJoCo position coordinate is finite.
    pub fn is_finite(&self) -> bool {
        self.data.qpos().iter().all(|x| x.is_finite())
    }

    /// The state in our convention.
    pub fn read_state(&self, q: &mut [f64], v: &mut [f64]) {
        self.conv.q_from_qpos(self.data.qpos(), q);
        self.conv.v_from_qvel(q, self.data.qvel(), v);
    }

    /// The actuator model.
    pub fn actuators(&self) -> &Actuators {
        &self.actuators
    }

    /// Commands joint torques `tau` (our joint order) until the next call; a PD servo holds
    /// its previous targets.
    pub fn apply_torques(&mut self, tau: &[f64]) {
        self.tau_cmd.copy_from_slice(tau);
    }

    /// Commands joint torques `tau`, the servo targets `q_d`, `v_d` (our joint order, see
    /// `Controller::servo_targets`) and the scales of the servos' position gains `gains`
    /// (`Command::gains`: 1, or a `[contact.relieve]` gain) until the next call.
    pub fn apply_command(&mut self, tau: &[f64], q_d: &[f64], v_d: &[f64], gains: &[f64]) {
        self.tau_cmd.copy_from_slice(tau);
        self.q_d.copy_from_slice(q_d);
        self.v_d.copy_from_slice(v_d);
        self.actuators.set_gain_scales(gains);
    }

    /// The actuator model at the current MuJoCo state → `ctrl`.
    fn actuate(&mut self) {
        self.ctrl.fill(0.0);
        for (k, &(a, scale)) in self.drive.iter().enumerate() {
            let q = self.data.qpos()[self.conv.mj_qpos(k)];
            let qd = self.data.qvel()[self.conv.mj_dof(k)];
            let t = self
                .actuators
                .torque(k, self.tau_cmd[k], self.q_d[k], self.v_d[k], q, qd);
            self.ctrl[a] = t / scale;
        }
        self.data.ctrl_mut().copy_from_slice(&self.ctrl);
    }

    /// Steps MuJoCo through the controller period starting at `t`: the pushes active at each
    /// substep, then the thermal model from the actuator forces applied.
    pub fn step(&mut self, t: f64) -> Result<(), RunError> {
        for sub in 0..self.substeps {
            let ts = t + sub as f64 * self.timestep;
            for &b in &self.pushed {
                let f = push_force(&self.pushes, ts, b);
                self.data.xfrc_applied_mut()[b] = [f[0], f[1], f[2], 0.0, 0.0, 0.0];
            }
            self.actuate();
            self.data.step();
            if let Some(h) = &mut self.heat {
                self.applied.fill(0.0);
                let nu = self.ctrl.len();
                for (a, f) in self.data.actuator_force().iter().take(nu).enumerate() {
                    if let Some(k) = self.conv.actuator_joint(a) {
                        self.applied[k] += f;
                    }
                }
                servo_damping(&self.actuators, &self.conv, &self.data, &mut self.applied);
                h.step(&self.applied)
                    .map_err(|e| RunError::Program(e.to_string()))?;
            }
        }
        Ok(())
    }

    /// Joint torques the actuators applied in the last substep (our joint order, N m): MuJoCo's
    /// actuator forces, less a servo's damping MuJoCo integrates as joint damping.
    pub fn applied_torques(&self) -> Vec<f64> {
        let mut a = vec![0.0; self.applied.len()];
        for (i, f) in self
            .data
            .actuator_force()
            .iter()
            .take(self.ctrl.len())
            .enumerate()
        {
            if let Some(k) = self.conv.actuator_joint(i) {
                a[k] += f;
            }
        }
        servo_damping(&self.actuators, &self.conv, &self.data, &mut a);
        a
    }

    /// Sole frame of contact `f` in the world: rotation and origin.
    pub fn sole(&self, f: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let foot = &self.scene.feet[f];
        let r = Matrix3::from_row_slice(&self.data.xmat()[foot.body]);
        let p = Vector3::from(self.data.xpos()[foot.body]);
        let rot = r * foot.placement.rot;
        let o = p + r * foot.placement.trans;
        (rot, o)
    }

    fn is_table_foot(&self, f: usize) -> bool {
        self.scene
            .table
            .as_ref()
            .is_some_and(|t| t.is_table_foot(f))
    }

    /// The measurements of the last substep.
    pub fn sense(&self) -> Sensors<'a> {
        let scene = self.scene;
        let mj: &'a MjModel = &scene.model;
        let data = &self.data;
        let nfeet = scene.feet.len();
        let mut force = vec![Vector3::zeros(); nfeet];
        let mut moment_xy = vec![[0.0f64; 2]; nfeet];
        // The contact forces' moment about the world origin.
        let mut moment = vec![Vector3::zeros(); nfeet];
        let mut fz_sum = vec![0.0f64; nfeet];
        let mut touching = vec![false; nfeet];
        let mut non_foot = false;
        let mut table_contact = false;
        let mut table_intruder = None;
        let ncon = data.ffi().ncon as usize;
        for i in 0..ncon {
            let c = &data.contact()[i];
            let (g1, g2) = (c.geom1 as usize, c.geom2 as usize);
            let table_geom = scene.table.as_ref().map(|tb| tb.geom);
            let (other, on_table) = if scene.is_ground(g1) {
                (g2, false)
            } else if scene.is_ground(g2) {
                (g1, false)
            } else if Some(g1) == table_geom {
                (g2, true)
            } else if Some(g2) == table_geom {
                (g1, true)
            } else {
                continue;
            };
            let f = if on_table {
                // Only a pad is a table contact; any other robot geom on the table intrudes.
                match scene.table.as_ref().and_then(|tb| tb.pad_foot(other)) {
                    Some(f) => f,
                    None => {
                        table_contact = true;
                        if table_intruder.is_none() {
                            let body = mj.geom_bodyid()[other] as usize;
                            table_intruder =
                                Some(mj.id_to_name(MjtObjBase::mjOBJ_BODY, body).unwrap_or("?"));
                        }
                        continue;
                    }
                }
            } else {
                let body = mj.geom_bodyid()[other] as usize;
                // A hand resting on a table is not a foot: on the floor it counts as a fall.
                match (0..nfeet).find(|&f| {
                    scene.feet[f].members.contains(&body)
                        && !self.is_table_foot(f)
                        && !scene.feet[f].self_contact
                }) {
                    Some(f) => f,
                    None => {
                        non_foot = true;
                        continue;
                    }
                }
            };
            touching[f] = true;
            let local = data.contact_force(i);
            let fr = &c.frame;
            let n = Vector3::new(fr[0], fr[1], fr[2]);
            let t1 = Vector3::new(fr[3], fr[4], fr[5]);
            let t2 = Vector3::new(fr[6], fr[7], fr[8]);
            let mut fw = n * local[0] + t1 * local[1] + t2 * local[2];
            // The normal points from geom1 to geom2; the force is on geom2.
            if other == g1 {
                fw = -fw;
            }
            force[f] += fw;
            moment[f] += Vector3::new(c.pos[0], c.pos[1], c.pos[2]).cross(&fw);
            fz_sum[f] += fw.z;
            moment_xy[f][0] += fw.z * c.pos[0];
            moment_xy[f][1] += fw.z * c.pos[1];
        }
        // Self-contacts: what MuJoCo carries through their pad pairs.
        for (f, foot) in scene.feet.iter().enumerate() {
            if let Some(p) = &foot.pads {
                (force[f], touching[f]) = crate::pads::pair_force(p, data);
            }
        }
        let mut feet = Vec::with_capacity(nfeet);
        let mut support_pts: Vec<[f64; 2]> = Vec::with_capacity(8 * nfeet);
        for f in 0..nfeet {
            let (rot, o) = self.sole(f);
            let mu = self.contacts[f].mu;
            if scene.feet[f].self_contact {
                let local = rot.transpose() * force[f];
                let mut x = self_contact_sample(&self.contacts[f], &local, &force[f]);
                x.touching = touching[f];
                x.sole = [o.x, o.y, o.z];
                x.yaw = rot[(1, 0)].atan2(rot[(0, 0)]);
                feet.push(x);
                continue;
            }
            // A table contact is measured in world axes (the top's normal is world z), without a
            // CoP: a point contact has none.
            let table_foot = self.is_table_foot(f);
            let fl = if table_foot {
                force[f]
            } else {
                rot.transpose() * force[f]
            };
            let normal = fl.z;
            let (cop, cop_world, margin, fuse) = if table_foot {
                let fu = if normal > FORCE_FLOOR {
                    (fl.x * fl.x + fl.y * fl.y).sqrt() / (mu * normal)
                } else {
                    f64::NAN
                };
                ([f64::NAN; 2], [f64::NAN; 2], f64::NAN, fu)
            } else if normal > FORCE_FLOOR && fz_sum[f] > 0.0 {
                let cw = [moment_xy[f][0] / fz_sum[f], moment_xy[f][1] / fz_sum[f]];
                // Contact points lie on the floor; project into the sole frame.
                let d = Vector3::new(cw[0] - o.x, cw[1] - o.y, -o.z);
                let l = rot.transpose() * d;
                let cop = [l.x, l.y];
                let m = polygon_margin(&scene.feet[f].polygon, cop);
                let fu = (fl.x * fl.x + fl.y * fl.y).sqrt() / (mu * normal);
                (cop, cw, m, fu)
            } else {
                ([f64::NAN; 2], [f64::NAN; 2], f64::NAN, f64::NAN)
            };
            feet.push(FootSample {
                measured: [force[f].x, force[f].y, force[f].z],
                normal,
                cop,
                cop_world,
                cop_margin: margin,
                friction_use: fuse,
                touching: touching[f],
                sole: [o.x, o.y, o.z],
                yaw: rot[(1, 0)].atan2(rot[(0, 0)]),
                tilt: rot[(2, 2)].clamp(-1.0, 1.0).acos(),
                // What a force/torque sensor at the contact frame reads (the sole's, or the
                // wrist's of a table contact), in the frame's axes, about its origin.
                wrench: Some({
                    let (f_local, n) = (
                        rot.transpose() * force[f],
                        rot.transpose() * (moment[f] - o.cross(&force[f])),
                    );
                    [f_local.x, f_local.y, f_local.z, n.x, n.y, n.z]
                }),
                ..FootSample::default()
            });
            if normal > FORCE_FLOOR && !table_foot {
                for p in &scene.feet[f].polygon {
                    let w = rot * Vector3::new(p[0], p[1], 0.0) + o;
                    support_pts.push([w.x, w.y]);
                }
            }
        }
        // The support polygon and total CoP are the floor's (table contacts left out).
        let on_floor = |f: &usize| !self.is_table_foot(*f);
        let fz_total: f64 = (0..nfeet).filter(on_floor).map(|f| fz_sum[f]).sum();
        let (cop_total, support_margin) = if fz_total > FORCE_FLOOR {
            let c = [
                (0..nfeet)
                    .filter(on_floor)
                    .map(|f| moment_xy[f][0])
                    .sum::<f64>()
                    / fz_total,
                (0..nfeet)
                    .filter(on_floor)
                    .map(|f| moment_xy[f][1])
                    .sum::<f64>()
                    / fz_total,
            ];
            let hull = wbc_gait::polygon::convex_hull(&support_pts);
            (c, wbc_gait::polygon::margin(&hull, c))
        } else {
            ([f64::NAN; 2], f64::NAN)
        };
        Sensors {
            feet,
            cop_total,
            support_margin,
            non_foot_contact: non_foot,
            table_contact,
            table_intruder,
            base_height: self.base_height(),
        }
    }
}

/// Pushes active at time `t`: force per MuJoCo body.
fn push_force(pushes: &[(usize, Push)], t: f64, body: usize) -> [f64; 3] {
    let mut f = [0.0; 3];
    for (b, p) in pushes {
        if *b == body && t >= p.start && t < p.start + p.duration {
            for (x, y) in f.iter_mut().zip(&p.force) {
                *x += y;
            }
        }
    }
    f
}

/// The sample of a `between` contact from the force its pads carry, `local` in the contact
/// frame's axes and `world` in world axes (on the first link): the normal force along the
/// program's normal and the friction use; no CoP, no slip (it is not a sole).
fn self_contact_sample(
    c: &ContactProgram,
    local: &Vector3<f64>,
    world: &Vector3<f64>,
) -> FootSample {
    let n = c.normal.unwrap_or_else(V3::z);
    let normal = local.dot(&n);
    let tangential = (local - n * normal).norm();
    FootSample {
        measured: [world.x, world.y, world.z],
        normal,
        cop: [f64::NAN; 2],
        cop_world: [f64::NAN; 2],
        cop_margin: f64::NAN,
        friction_use: if normal > FORCE_FLOOR {
            tangential / (c.mu * normal)
        } else {
            f64::NAN
        },
        ..FootSample::default()
    }
}

/// Per our joint: the MuJoCo actuator that drives it and its `gear · gain` (`ctrl = τ / that`),
/// and the saturation bounds: the program's torque limits (URDF effort) intersected with the
/// actuator's control range (times `gear · gain`), force range and the joint's actuator force
/// range, each where MuJoCo limits it.
#[allow(clippy::type_complexity)]
fn drive_map(
    conv: &Convention,
    program: &Program,
    mj: &MjModel,
) -> Result<(Vec<(usize, f64)>, Vec<f64>, Vec<f64>), RunError> {
    let nj = program.model.nj();
    let (mut drive, mut lower, mut upper) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..nj {
        let j = conv.mj_joint(k);
        let name = &program.model.joint(k).name;
        let a = (0..mj.ffi().nu as usize)
            .find(|&a| conv.actuator_joint(a) == Some(k))
            .ok_or_else(|| {
                RunError::Program(format!("no MuJoCo actuator drives joint `{name}`"))
            })?;
        let scale = mj.actuator_gear()[a][0] * mj.actuator_gainprm()[a][0];
        if !(scale.is_finite() && scale != 0.0) {
            return Err(RunError::Program(format!(
                "the MuJoCo actuator of joint `{name}` has gear × gain = {scale}"
            )));
        }
        let (mut lo, mut hi) = (
            program.limits.torque_lower[k],
            program.limits.torque_upper[k],
        );
        let mut clip = |r: [f64; 2]| {
            lo = lo.max(r[0].min(r[1]));
            hi = hi.min(r[0].max(r[1]));
        };
        if mj.actuator_ctrllimited()[a] {
            let r = mj.actuator_ctrlrange()[a];
            clip([r[0] * scale, r[1] * scale]);
        }
        if mj.actuator_forcelimited()[a] {
            clip(mj.actuator_forcerange()[a]);
        }
        if mj.jnt_actfrclimited()[j] {
            clip(mj.jnt_actfrcrange()[j]);
        }
        drive.push((a, scale));
        lower.push(lo);
        upper.push(hi);
    }
    Ok((drive, lower, upper))
}

/// Subtracts from `applied` (actuator forces, our joint order) the part of each servo's `kd q̇`
/// the plant sent through `ctrl` for MuJoCo's implicit joint damping to take back
/// ([`Actuators::implicit_damping`]), at the velocity after the substep, as MuJoCo used it.
fn servo_damping(
    actuators: &Actuators,
    conv: &Convention,
    data: &MjData<&MjModel>,
    applied: &mut [f64],
) {
    let qvel = data.qvel();
    for (k, a) in applied.iter_mut().enumerate() {
        *a -= actuators.implicit_damping(k) * qvel[conv.mj_dof(k)];
    }
}
