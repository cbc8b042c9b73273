//! Rigid-body algorithms on a [`Model`], writing into a preallocated [`Data`].
//!
//! Everything is computed in the **world frame** with spatial vectors taken at the world origin
//! (Featherstone's "ground" coordinates). Then the velocity of a child is the parent's plus the
//! joint's `S q̇`, body forces accumulate up the tree by plain addition, and composite inertias are
//! sums: each algorithm is one forward and/or one backward sweep without per-body transforms of
//! spatial vectors. The floating-base dynamics (METHOD.md §1) read
//! `M(q) v̇ + n(q, v) = Sᵀ τ + Σ Jᵢᵀ wᵢ` with `n = C(q, v) v + g(q)`.
//!
//! No function here allocates: all storage lives in [`Data`], sized once by [`Data::new`].

use crate::model::{JointKind, Model, Root};
use crate::spatial::{Force, Inertia, Motion, Se3, M3, V3};
use nalgebra::{Quaternion, UnitQuaternion};

/// Reference frame in which a frame Jacobian, velocity or acceleration is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reference {
    /// Linear part: velocity of the frame origin; both parts in world axes (Pinocchio's
    /// `LOCAL_WORLD_ALIGNED`).
    WorldAligned,
    /// Linear part: velocity of the frame origin; both parts in the frame's own axes (`LOCAL`).
    Local,
}

/// Results and scratch of the algorithms, sized for one model.
#[derive(Clone, Debug)]
pub struct Data {
    nv: usize,
    /// First velocity index and count of each body's joint (`count` 6 for a free-flyer root).
    dofs: Vec<(usize, usize)>,
    /// For each velocity index `c`, the rows `r ≤ c` where `M[r, c]` can be non-zero (the DoFs
    /// of the body's ancestors and its own, up to `c`), as contiguous runs
    /// `support[support_start[c]..support_start[c + 1]]`.
    support: Vec<std::ops::Range<usize>>,
    support_start: Vec<usize>,
    /// Per body: when its tree rotation is a signed permutation (joint axes along ±x/±y/±z
    /// without a tilt, the usual case), column `j` is `sign_j · e_{perm_j}`, so composing with it
    /// only shuffles the parent's columns.
    tree_perm: Vec<Option<[(usize, f64); 3]>>,
    /// World placement of every body frame.
    pub body_placements: Vec<Se3>,
    /// World placement of every frame of the model (filled by [`update_frames`]).
    pub frame_placements: Vec<Se3>,
    /// Spatial velocity of every body (world axes, at the world origin).
    pub body_velocities: Vec<Motion>,
    /// Spatial acceleration of every body at `v̇ = 0`, without gravity (the drift).
    pub body_drifts: Vec<Motion>,
    /// Spatial acceleration of every body in the last [`rnea`] (gravity offset included).
    accelerations: Vec<Motion>,
    /// Motion subspace, one world spatial vector per velocity index.
    pub motion_subspace: Vec<Motion>,
    /// World inertia of every body.
    world_inertias: Vec<Inertia>,
    /// Composite (subtree) inertia of every body.
    composite: Vec<Inertia>,
    /// Body forces accumulated over subtrees.
    forces: Vec<Force>,
    /// Joint-space inertia matrix `M`, column-major `nv × nv`, both triangles filled.
    pub mass_matrix: Vec<f64>,
    /// Nonlinear effects `n(q, v) = C v + g` (filled by [`compute_all`]).
    pub nonlinear: Vec<f64>,
    /// Generalized gravity `g(q)` (filled by [`compute_all`]).
    pub gravity: Vec<f64>,
    /// Generalized forces of the last [`rnea`].
    pub tau: Vec<f64>,
    /// Centre of mass in world coordinates.
    pub com: V3,
    /// CoM velocity.
    pub com_velocity: V3,
    /// CoM acceleration at `v̇ = 0` (drift `J̇_com v`).
    pub com_drift: V3,
    /// CoM Jacobian, column-major `3 × nv`.
    pub com_jacobian: Vec<f64>,
    /// Centroidal momentum matrix `A_G` (linear, angular about the CoM; world axes), `6 × nv`.
    pub centroidal_matrix: Vec<f64>,
    /// Centroidal momentum `A_G v`.
    pub centroidal_momentum: Force,
    /// Centroidal momentum drift `Ȧ_G v`.
    pub centroidal_drift: Force,
    /// Total mass.
    pub mass: f64,
}

impl Data {
    /// Allocates every buffer the algorithms need for `model`.
    pub fn new(model: &Model) -> Data {
        let nb = model.bodies.len();
        let nv = model.nv();
        let mut dofs = Vec::with_capacity(nb);
        dofs.push((0, model.base_nv()));
        for k in 0..model.nj() {
            dofs.push((model.joint_v_index(k), 1));
        }
        // Structural sparsity of M from the tree: column c couples with the ancestors' DoFs.
        let mut support = Vec::new();
        let mut support_start = vec![0];
        for (i, &(start, count)) in dofs.iter().enumerate() {
            let mut chain = Vec::new();
            let mut b = model.bodies[i].parent;
            while let Some(bi) = b {
                let (s, n) = dofs[bi];
                chain.extend(s..s + n);
                b = model.bodies[bi].parent;
            }
            chain.sort_unstable();
            for col in start..start + count {
                // The free-flyer rows are filled apart (one transform instead of six dots).
                let base = model.base_nv();
                let rows: Vec<usize> = chain
                    .iter()
                    .copied()
                    .chain(start..=col)
                    .filter(|&r| r >= base)
                    .collect();
                let mut k = 0;
                while k < rows.len() {
                    let mut e = k + 1;
                    while e < rows.len() && rows[e] == rows[e - 1] + 1 {
                        e += 1;
                    }
                    support.push(rows[k]..rows[e - 1] + 1);
                    k = e;
                }
                support_start.push(support.len());
            }
        }
        let tree_perm = model
            .bodies
            .iter()
            .map(|b| signed_permutation(&b.tree.rot))
            .collect();
        Data {
            nv,
            dofs,
            support,
            support_start,
            tree_perm,
            body_placements: vec![Se3::IDENTITY; nb],
            frame_placements: vec![Se3::IDENTITY; model.frames.len()],
            body_velocities: vec![Motion::ZERO; nb],
            body_drifts: vec![Motion::ZERO; nb],
            accelerations: vec![Motion::ZERO; nb],
            motion_subspace: vec![Motion::ZERO; nv],
            world_inertias: vec![Inertia::default(); nb],
            composite: vec![Inertia::default(); nb],
            forces: vec![Force::ZERO; nb],
            mass_matrix: vec![0.0; nv * nv],
            nonlinear: vec![0.0; nv],
            gravity: vec![0.0; nv],
            tau: vec![0.0; nv],
            com: V3::zeros(),
            com_velocity: V3::zeros(),
            com_drift: V3::zeros(),
            com_jacobian: vec![0.0; 3 * nv],
            centroidal_matrix: vec![0.0; 6 * nv],
            centroidal_momentum: Force::ZERO,
            centroidal_drift: Force::ZERO,
            mass: model.mass(),
        }
    }

    /// Number of velocity coordinates.
    pub fn nv(&self) -> usize {
        self.nv
    }

    /// Entry `(i, j)` of the mass matrix.
    pub fn m(&self, i: usize, j: usize) -> f64 {
        self.mass_matrix[j * self.nv + i]
    }

    /// Velocity indices moved by body `b`'s own joint.
    #[inline(always)]
    pub fn body_dofs(&self, b: usize) -> std::ops::Range<usize> {
        let (s, n) = self.dofs[b];
        s..s + n
    }
}

/// Rotation of the free-flyer quaternion `q[3..7] = (x, y, z, w)`, normalised.
#[inline]
fn base_rotation(q: &[f64]) -> M3 {
    let uq = UnitQuaternion::from_quaternion(Quaternion::new(q[6], q[3], q[4], q[5]));
    *uq.to_rotation_matrix().matrix()
}

/// Placement of the root body.
#[inline]
fn root_placement(model: &Model, q: &[f64]) -> Se3 {
    match model.root {
        Root::FreeFlyer => Se3::new(base_rotation(q), V3::new(q[0], q[1], q[2])),
        Root::Fixed => model.root_placement,
    }
}

/// `[(perm, sign); 3]` when every column of `r` is exactly a signed unit vector.
fn signed_permutation(r: &M3) -> Option<[(usize, f64); 3]> {
    let mut out = [(0, 0.0); 3];
    for (j, o) in out.iter_mut().enumerate() {
        let col = r.column(j);
        let k = (0..3).find(|&k| col[k].abs() == 1.0)?;
        if (0..3).any(|i| i != k && col[i] != 0.0) {
            return None;
        }
        *o = (k, col[k]);
    }
    Some(out)
}

/// `parent ∘ tree ∘ joint(q)` for a one-DoF joint about / along local `z`.
#[inline(always)]
fn child_placement(
    parent: &Se3,
    tree: &Se3,
    perm: &Option<[(usize, f64); 3]>,
    kind: JointKind,
    q: f64,
) -> Se3 {
    let rot = match perm {
        Some(p) => {
            let c = |j: usize| parent.rot.column(p[j].0) * p[j].1;
            M3::from_columns(&[c(0), c(1), c(2)])
        }
        None => parent.rot * tree.rot,
    };
    let mut trans = parent.rot * tree.trans + parent.trans;
    match kind {
        JointKind::Revolute => {
            let (s, c) = q.sin_cos();
            let c0 = rot.column(0).into_owned();
            let c1 = rot.column(1).into_owned();
            let mut r = rot;
            r.set_column(0, &(c0 * c + c1 * s));
            r.set_column(1, &(c1 * c - c0 * s));
            Se3::new(r, trans)
        }
        JointKind::Prismatic => {
            trans += rot.column(2) * q;
            Se3::new(rot, trans)
        }
    }
}

/// World motion subspace column of a one-DoF joint whose child body sits at `x`.
#[inline(always)]
fn joint_axis(kind: JointKind, x: &Se3) -> Motion {
    let z = x.rot.column(2).into_owned();
    match kind {
        // Rotation about the axis through x.trans: velocity of the point at the origin is p × a.
        JointKind::Revolute => Motion {
            lin: x.trans.cross(&z),
            ang: z,
        },
        JointKind::Prismatic => Motion {
            lin: z,
            ang: V3::zeros(),
        },
    }
}

/// Free-flyer motion subspace: world spatial vectors of unit body-frame base velocities.
#[inline]
fn base_axes(x: &Se3, out: &mut [Motion]) {
    for k in 0..3 {
        let r = x.rot.column(k).into_owned();
        out[k] = Motion {
            lin: r,
            ang: V3::zeros(),
        };
        out[3 + k] = Motion {
            lin: x.trans.cross(&r),
            ang: r,
        };
    }
}

/// `Σ_k S_k x_k` over a body's own velocity indices.
#[inline(always)]
fn subspace_times(s: &[Motion], x: &[f64]) -> Motion {
    let mut m = Motion::ZERO;
    for (sk, xk) in s.iter().zip(x) {
        m.lin += sk.lin * *xk;
        m.ang += sk.ang * *xk;
    }
    m
}

/// Forward kinematics of placements and motion subspaces only.
pub fn forward_placements(model: &Model, data: &mut Data, q: &[f64]) {
    let x0 = root_placement(model, q);
    data.body_placements[0] = x0;
    if model.root == Root::FreeFlyer {
        base_axes(&x0, &mut data.motion_subspace[0..6]);
    }
    for i in 1..model.bodies.len() {
        let b = &model.bodies[i];
        let kind = b.joint.as_ref().map_or(JointKind::Revolute, |j| j.kind);
        let p = b.parent.unwrap_or(0);
        let k = i - 1;
        let x = child_placement(
            &data.body_placements[p],
            &b.tree,
            &data.tree_perm[i],
            kind,
            q[model.joint_q_index(k)],
        );
        data.body_placements[i] = x;
        data.motion_subspace[model.joint_v_index(k)] = joint_axis(kind, &x);
    }
}

/// Forward kinematics: placements, motion subspaces, body velocities and drift accelerations.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) {
    forward_placements(model, data, q);
    let nb = model.bodies.len();
    let r0 = data.body_dofs(0);
    data.body_velocities[0] = subspace_times(&data.motion_subspace[r0.clone()], &v[r0]);
    data.body_drifts[0] = Motion::ZERO;
    for i in 1..nb {
        let p = model.bodies[i].parent.unwrap_or(0);
        let vi = model.joint_v_index(i - 1);
        let sq = data.motion_subspace[vi].scaled(v[vi]);
        let vp = data.body_velocities[p];
        data.body_velocities[i] = vp + sq;
        // Ṡ q̇ = v_i × S q̇ = v_parent × S q̇ (S × S = 0).
        data.body_drifts[i] = data.body_drifts[p] + vp.cross(&sq);
    }
}

/// World inertias of all bodies from the current placements:
/// `c = R c_b + p`, `I_O = R I_c Rᵀ + m (|c|² 1 − c cᵀ)`, `h = m c`.
fn update_world_inertias(model: &Model, data: &mut Data) {
    for (i, b) in model.bodies.iter().enumerate() {
        let x = &data.body_placements[i];
        let bi = &b.inertia;
        let m = bi.mass;
        let c = x.rot * bi.com + x.trans;
        // R I Rᵀ is symmetric: form A = R I, then only the upper triangle of A Rᵀ.
        let a = x.rot * bi.inertia;
        let r = &x.rot;
        let e = |i: usize, j: usize| {
            a[(i, 0)] * r[(j, 0)] + a[(i, 1)] * r[(j, 1)] + a[(i, 2)] * r[(j, 2)]
        };
        let (xx, yy, zz) = (c.x * c.x, c.y * c.y, c.z * c.z);
        let i00 = e(0, 0) + m * (yy + zz);
        let i11 = e(1, 1) + m * (xx + zz);
        let i22 = e(2, 2) + m * (xx + yy);
        let i01 = e(0, 1) - m * c.x * c.y;
        let i02 = e(0, 2) - m * c.x * c.z;
        let i12 = e(1, 2) - m * c.y * c.z;
        data.world_inertias[i] = Inertia {
            mass: m,
            h: c * m,
            rot: M3::new(i00, i01, i02, i01, i11, i12, i02, i12, i22),
        };
    }
}

/// Recursive Newton–Euler: `τ = M(q) a + n(q, v)` into `data.tau`, `a` in our `v` layout.
pub fn rnea<'d>(model: &Model, data: &'d mut Data, q: &[f64], v: &[f64], a: &[f64]) -> &'d [f64] {
    forward_placements(model, data, q);
    update_world_inertias(model, data);
    let g = Motion {
        lin: -model.gravity,
        ang: V3::zeros(),
    };
    let r0 = data.body_dofs(0);
    let v0 = subspace_times(&data.motion_subspace[r0.clone()], &v[r0.clone()]);
    let a0 = subspace_times(&data.motion_subspace[r0.clone()], &a[r0]) + g;
    data.body_velocities[0] = v0;
    data.accelerations[0] = a0;
    data.forces[0] = body_force(&data.world_inertias[0], &a0, &v0);
    for i in 1..model.bodies.len() {
        let p = model.bodies[i].parent.unwrap_or(0);
        let vi = model.joint_v_index(i - 1);
        let s = data.motion_subspace[vi];
        let sq = s.scaled(v[vi]);
        let vp = data.body_velocities[p];
        let vel = vp + sq;
        let acc = data.accelerations[p] + s.scaled(a[vi]) + vp.cross(&sq);
        data.body_velocities[i] = vel;
        data.accelerations[i] = acc;
        data.forces[i] = body_force(&data.world_inertias[i], &acc, &vel);
    }
    backward_forces(model, data);
    &data.tau
}

/// `f = I a + v ×* I v`.
#[inline(always)]
fn body_force(inertia: &Inertia, a: &Motion, v: &Motion) -> Force {
    inertia.mul(a) + v.cross_force(&inertia.mul(v))
}

/// Accumulates `data.forces` up the tree and projects them on the joints into `data.tau`.
fn backward_forces(model: &Model, data: &mut Data) {
    for i in (1..model.bodies.len()).rev() {
        let p = model.bodies[i].parent.unwrap_or(0);
        let f = data.forces[i];
        data.forces[p] += f;
        let vi = model.joint_v_index(i - 1);
        data.tau[vi] = data.motion_subspace[vi].dot(&f);
    }
    for k in data.body_dofs(0) {
        data.tau[k] = data.motion_subspace[k].dot(&data.forces[0]);
    }
}

/// Composite inertias `Ic_i = Σ_{subtree(i)} I_k` from the world inertias.
fn composite_inertias(model: &Model, data: &mut Data) {
    data.composite.copy_from_slice(&data.world_inertias);
    for i in (1..model.bodies.len()).rev() {
        let p = model.bodies[i].parent.unwrap_or(0);
        let c = data.composite[i];
        data.composite[p].add_assign(&c);
    }
}

/// Composite-rigid-body algorithm: `M(q)` into `data.mass_matrix`, from the current
/// placements and world inertias. With `CENTROIDAL`, also fills the centroidal matrix and the
/// CoM Jacobian, which are columns of `Ic_j S_j` too.
fn mass_matrix_from_composites<const CENTROIDAL: bool>(model: &Model, data: &mut Data) {
    let nv = data.nv;
    let total = data.composite[0];
    let inv_mass = 1.0 / total.mass;
    let com = total.h * inv_mass;
    data.com = com;
    let free = model.root == Root::FreeFlyer;
    let x0 = data.body_placements[0];
    for i in 0..model.bodies.len() {
        let ic = data.composite[i];
        for col in data.body_dofs(i) {
            // F = Ic_i S_col: the momentum generated by a unit rate of this DoF.
            let f = ic.mul(&data.motion_subspace[col]);
            if CENTROIDAL {
                let k = f.ang - com.cross(&f.lin);
                let cmm = &mut data.centroidal_matrix[6 * col..6 * col + 6];
                cmm[..3].copy_from_slice(f.lin.as_slice());
                cmm[3..].copy_from_slice(k.as_slice());
                let jc = f.lin * inv_mass;
                data.com_jacobian[3 * col..3 * col + 3].copy_from_slice(jc.as_slice());
            }
            // M[row, col] = S_row · F for every DoF on the path to the root (rows ≤ col).
            let column = &mut data.mass_matrix[col * nv..(col + 1) * nv];
            if free {
                // Base rows S_bᵀ F: linear Rᵀ f, angular Rᵀ (n + f × p).
                let lin = x0.rot.tr_mul(&f.lin);
                let ang = x0.rot.tr_mul(&(f.ang + f.lin.cross(&x0.trans)));
                column[..3].copy_from_slice(lin.as_slice());
                column[3..6].copy_from_slice(ang.as_slice());
            }
            let runs = &data.support[data.support_start[col]..data.support_start[col + 1]];
            for run in runs {
                let s = &data.motion_subspace[run.clone()];
                for (m, s) in column[run.clone()].iter_mut().zip(s) {
                    *m = s.dot(&f);
                }
            }
        }
    }
    // Mirror the support (and the base rows); entries outside it stay zero from `Data::new`.
    let base = if free { 6 } else { 0 };
    for col in base..nv {
        for row in 0..base {
            data.mass_matrix[row * nv + col] = data.mass_matrix[col * nv + row];
        }
        for run in &data.support[data.support_start[col]..data.support_start[col + 1]] {
            for row in run.clone() {
                data.mass_matrix[row * nv + col] = data.mass_matrix[col * nv + row];
            }
        }
    }
}

/// `M(q)` into `data.mass_matrix` (and the CoM into `data.com`).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d [f64] {
    forward_placements(model, data, q);
    update_world_inertias(model, data);
    composite_inertias(model, data);
    mass_matrix_from_composites::<false>(model, data);
    &data.mass_matrix
}

/// CoM and CoM Jacobian only: placements, subtree mass moments, `J_com`.
pub fn com_jacobian(model: &Model, data: &mut Data, q: &[f64]) {
    forward_placements(model, data, q);
    let nb = model.bodies.len();
    // Only mass and first moment are needed: (m, h) of each subtree.
    for i in 0..nb {
        let b = &model.bodies[i];
        let c = data.body_placements[i].act_point(&b.inertia.com);
        data.composite[i].mass = b.inertia.mass;
        data.composite[i].h = c * b.inertia.mass;
    }
    for i in (1..nb).rev() {
        let p = model.bodies[i].parent.unwrap_or(0);
        let (m, h) = (data.composite[i].mass, data.composite[i].h);
        data.composite[p].mass += m;
        data.composite[p].h += h;
    }
    let total = data.composite[0].mass;
    data.com = data.composite[0].h / total;
    for i in 0..nb {
        let (m, h) = (data.composite[i].mass, data.composite[i].h);
        for col in data.body_dofs(i) {
            let s = &data.motion_subspace[col];
            // Linear momentum of the subtree moving with S: m S_lin − h × S_ang.
            let l = (s.lin * m - h.cross(&s.ang)) / total;
            data.com_jacobian[3 * col..3 * col + 3].copy_from_slice(l.as_slice());
        }
    }
}

/// Everything a control tick needs: kinematics, `M`, `n`, `g`, CoM quantities, centroidal
/// momentum and drifts, and frame placements.
pub fn compute_all(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) {
    forward_kinematics(model, data, q, v);
    update_world_inertias(model, data);
    composite_inertias(model, data);
    mass_matrix_from_composites::<true>(model, data);
    // Velocity-product forces at v̇ = 0 without gravity: C(q, v) v.
    for i in 0..model.bodies.len() {
        data.forces[i] = body_force(
            &data.world_inertias[i],
            &data.body_drifts[i],
            &data.body_velocities[i],
        );
    }
    backward_forces(model, data);
    let g = Motion {
        lin: -model.gravity,
        ang: V3::zeros(),
    };
    for i in 0..model.bodies.len() {
        // Gravity on the whole subtree: Ic_i (−g).
        let fg = data.composite[i].mul(&g);
        for col in data.body_dofs(i) {
            let gi = data.motion_subspace[col].dot(&fg);
            data.gravity[col] = gi;
            data.nonlinear[col] = data.tau[col] + gi;
        }
    }
    // Momentum about the world origin, then shifted to the CoM.
    let total = data.composite[0];
    let h0 = data
        .world_inertias
        .iter()
        .zip(&data.body_velocities)
        .fold(Force::ZERO, |acc, (inertia, vel)| acc + inertia.mul(vel));
    let com = data.com;
    data.com_velocity = h0.lin / total.mass;
    data.centroidal_momentum = Force {
        lin: h0.lin,
        ang: h0.ang - com.cross(&h0.lin),
    };
    let f0 = data.forces[0];
    data.com_drift = f0.lin / total.mass;
    // d/dt (k_O − c × l) = k̇_O − c × l̇, since ċ ∥ l.
    data.centroidal_drift = Force {
        lin: f0.lin,
        ang: f0.ang - com.cross(&f0.lin),
    };
    update_frames(model, data);
}

/// World placements of all frames from the current body placements.
pub fn update_frames(model: &Model, data: &mut Data) {
    for (f, out) in model.frames.iter().zip(data.frame_placements.iter_mut()) {
        *out = data.body_placements[f.body].compose(&f.placement);
    }
}

/// World placement of frame `frame` from the current body placements.
#[inline]
pub fn frame_placement(model: &Model, data: &Data, frame: usize) -> Se3 {
    let f = &model.frames[frame];
    data.body_placements[f.body].compose(&f.placement)
}

/// Rotates both parts of a motion into the frame's axes when asked for [`Reference::Local`].
#[inline(always)]
fn express(m: Motion, rot: &M3, reference: Reference) -> Motion {
    match reference {
        Reference::WorldAligned => m,
        Reference::Local => Motion {
            lin: rot.tr_mul(&m.lin),
            ang: rot.tr_mul(&m.ang),
        },
    }
}

/// Frame Jacobian (`6 × nv`, column-major, linear rows first) into `out`. Only the columns of
/// the frame's ancestor joints are written; the others are zeroed.
pub fn frame_jacobian(
    model: &Model,
    data: &Data,
    frame: usize,
    reference: Reference,
    out: &mut [f64],
) {
    let x = frame_placement(model, data, frame);
    out.fill(0.0);
    let mut b = Some(model.frames[frame].body);
    while let Some(bi) = b {
        for col in data.body_dofs(bi) {
            let s = &data.motion_subspace[col];
            let m = express(
                Motion {
                    lin: s.velocity_at(&x.trans),
                    ang: s.ang,
                },
                &x.rot,
                reference,
            );
            out[6 * col..6 * col + 3].copy_from_slice(m.lin.as_slice());
            out[6 * col + 3..6 * col + 6].copy_from_slice(m.ang.as_slice());
        }
        b = model.bodies[bi].parent;
    }
}

/// Velocity of the frame (origin velocity and angular velocity) after [`forward_kinematics`].
pub fn frame_velocity(model: &Model, data: &Data, frame: usize, reference: Reference) -> Motion {
    let x = frame_placement(model, data, frame);
    let v = data.body_velocities[model.frames[frame].body];
    express(
        Motion {
            lin: v.velocity_at(&x.trans),
            ang: v.ang,
        },
        &x.rot,
        reference,
    )
}

/// Classical acceleration of the frame at `v̇ = 0` (the drift `J̇ v`): origin acceleration and
/// angular acceleration, after [`forward_kinematics`].
pub fn frame_drift(model: &Model, data: &Data, frame: usize, reference: Reference) -> Motion {
    let x = frame_placement(model, data, frame);
    let body = model.frames[frame].body;
    let v = data.body_velocities[body];
    let a = data.body_drifts[body];
    // ä_p = a_lin + α × p + ω × v_p for the body-fixed point p.
    let vp = v.velocity_at(&x.trans);
    express(
        Motion {
            lin: a.velocity_at(&x.trans) + v.ang.cross(&vp),
            ang: a.ang,
        },
        &x.rot,
        reference,
    )
}
