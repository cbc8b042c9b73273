//! Servo feedback of a task's error (`[task.servo]`, docs/method.md eq. (7.5)) on G1's walking
//! file: the offset moves only the swing leg, removes the foot's error to first order (checked by
//! the forward kinematics of the offset configuration) and its velocity error exactly, vanishes
//! while the foot's contact is active and after a failed tick, reaches `servo_targets`, and
//! allocates nothing.

#![allow(clippy::needless_range_loop)]

mod common;

use common::alloc::allocations;
use common::compile_example;
use wbc_compiler::robots::Robot;
use wbc_runtime::controller::{Controller, Orientation, Pose, Position, Target};
use wbc_runtime::dynamics::{self, Data};
use wbc_runtime::program::TaskKind;

#[global_allocator]
static GLOBAL: common::alloc::Counting = common::alloc::Counting;

#[test]
fn the_offset_removes_a_swing_foot_error_through_its_leg_only() {
    let p = compile_example("g1_walk_robust");
    let model = &p.model;
    let (nj, dt) = (model.nj(), p.dt);
    let q = Robot::G1.standing(model);
    let v = vec![0.0; model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let task = c.task("right_foot_pose").unwrap();
    let contact = c.contact("right_foot").unwrap();
    let servo = p
        .tasks
        .iter()
        .find(|t| t.name == "right_foot_pose")
        .unwrap();
    let (gain, limit) = (servo.servo.unwrap().gain, servo.servo.unwrap().limit);
    let TaskKind::Frame { frame } = servo.kind else {
        panic!("right_foot_pose is a frame task")
    };
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(
        cmd.servo_offset().iter().all(|x| *x == 0.0),
        "both feet in contact: no offset"
    );

    // Lift the right foot's contact and ask its task for a foot 4 mm higher and pitched 0.01
    // rad (small: what is left after the offset is of second order).
    c.set_contact_active(contact, false).unwrap();
    let pose0 = c.reference(task).pose().unwrap();
    let p0 = pose0.position.0;
    let r = Orientation::from_rpy(0.0, 0.01, 0.0).matrix() * pose0.orientation.matrix();
    let target = Pose {
        position: Position([p0[0], p0[1], p0[2] + 0.004]),
        orientation: Orientation::from_matrix(&r),
    };
    c.set_reference(task, Target::Pose(target), &[0.0; 6], &[0.0; 6])
        .unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let e0: Vec<f64> = c.task_error(task).to_vec();
    let off = cmd.servo_offset().to_vec();
    // The right leg's joints: hip (pitch, roll, yaw), knee, ankle (pitch, roll).
    let right: Vec<bool> = (0..nj)
        .map(|k| {
            let n = &model.joint(k).name;
            ["right_hip_", "right_knee", "right_ankle_"]
                .iter()
                .any(|s| n.starts_with(s))
        })
        .collect();
    assert_eq!(right.iter().filter(|r| **r).count(), 6);
    for k in 0..nj {
        if right[k] {
            assert!(off[k].abs() <= limit, "{}: {}", model.joint(k).name, off[k]);
        } else {
            assert_eq!(
                off[k],
                0.0,
                "{} is not in the swing leg",
                model.joint(k).name
            );
        }
    }
    assert!(off.iter().any(|x| x.abs() > 1e-3), "an offset: {off:?}");

    // The configuration with the offset divided by the gain puts the foot where the task wants
    // it, to first order: the error shrinks to a small fraction of what it was.
    let mut q1 = q.clone();
    for k in 0..nj {
        q1[model.joint_q_index(k)] += off[k] / gain;
    }
    let mut data = Data::new(model);
    dynamics::compute_all(model, &mut data, &q1, &v);
    let x = dynamics::frame_placement(model, &data, frame);
    let dp = (x.trans - nalgebra::Vector3::from(target.position.0)).norm();
    let rel = target.orientation.matrix() * x.rot.transpose();
    let angle = ((rel.trace() - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
    let (ep, ea) = (
        (e0[0] * e0[0] + e0[1] * e0[1] + e0[2] * e0[2]).sqrt(),
        (e0[3] * e0[3] + e0[4] * e0[4] + e0[5] * e0[5]).sqrt(),
    );
    println!("error before {ep:.4} m / {ea:.4} rad, after the offset {dp:.5} m / {angle:.5} rad");
    assert!(ep > 0.0039 && ea > 0.0099, "the error asked for: {e0:?}");
    assert!(dp < 0.05 * ep, "position error left: {dp} of {ep}");
    assert!(angle < 0.05 * ea, "orientation error left: {angle} of {ea}");

    // With the foot at rest and a reference velocity, the velocity part maps that velocity
    // error onto the leg's joints: J_j (q̇ offset / gain) = v_ref − J v, to the damping.
    let v_ref = [0.0, 0.05, 0.1, 0.0, 0.2, 0.0];
    c.set_reference(task, Target::Pose(target), &v_ref, &[0.0; 6])
        .unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let dv = cmd.servo_velocity().to_vec();
    let nv = model.nv();
    let mut jac = vec![0.0; 6 * nv];
    let mut data0 = Data::new(model);
    dynamics::compute_all(model, &mut data0, &q, &v);
    dynamics::frame_jacobian(
        model,
        &data0,
        frame,
        dynamics::Reference::WorldAligned,
        &mut jac,
    );
    for r in 0..6 {
        let got: f64 = (0..nj)
            .map(|k| jac[6 * model.joint_v_index(k) + r] * dv[k] / gain)
            .sum();
        assert!(
            (got - v_ref[r]).abs() < 2e-3,
            "row {r}: {got} for {}",
            v_ref[r]
        );
    }
    for k in (0..nj).filter(|&k| !right[k]) {
        assert_eq!(dv[k], 0.0);
    }

    // The servo targets carry both.
    let (mut q_d, mut v_d) = (vec![0.0; nj], vec![0.0; nj]);
    c.servo_targets(&q, &v, &cmd, &mut q_d, &mut v_d).unwrap();
    let off = cmd.servo_offset().to_vec();
    for k in 0..nj {
        let (iq, iv) = (model.joint_q_index(k), model.joint_v_index(k));
        let a = cmd.vdot()[iv];
        let plain = q[iq] + v[iv] * dt + 0.5 * a * dt * dt;
        assert!((q_d[k] - plain - off[k]).abs() < 1e-12);
        assert!((v_d[k] - (v[iv] + a * dt) - dv[k]).abs() < 1e-12);
    }

    // The contact back on: the stance foot keeps the solution's targets.
    c.set_contact_active(contact, true).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(cmd.servo_offset().iter().all(|x| *x == 0.0));

    // A failed tick (a non-finite state): the zero command, no offset.
    c.set_contact_active(contact, false).unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    assert!(cmd.servo_offset().iter().any(|x| *x != 0.0));
    let mut bad = v.clone();
    bad[7] = f64::NAN;
    assert!(c.step(&q, &bad, &mut cmd).is_err());
    assert!(cmd.is_safe());
    assert!(cmd.servo_offset().iter().all(|x| *x == 0.0));
    assert!(cmd.servo_velocity().iter().all(|x| *x == 0.0));
}

#[test]
fn servo_feedback_allocates_nothing() {
    let p = compile_example("g1_walk_robust");
    let model = &p.model;
    let nj = model.nj();
    let q = Robot::G1.standing(model);
    let v = vec![0.0; model.nv()];
    let mut c = Controller::new(&p).unwrap();
    let mut cmd = c.command();
    let task = c.task("left_foot_pose").unwrap();
    let contact = c.contact("left_foot").unwrap();
    c.step(&q, &v, &mut cmd).unwrap();
    let pose0 = c.reference(task).pose().unwrap();
    let (mut q_d, mut v_d) = (vec![0.0; nj], vec![0.0; nj]);
    let mut with_offset = 0;
    let before = allocations();
    for i in 0..2_000 {
        // Swing every other 100 ticks, the foot asked up and down by 1 cm.
        let swing = (i / 100) % 2 == 1;
        c.set_contact_active(contact, !swing).unwrap();
        let mut target = pose0;
        target.position.0[2] += 0.01 * (i as f64 * 0.01).sin();
        c.set_reference(task, Target::Pose(target), &[0.0; 6], &[0.0; 6])
            .unwrap();
        let _ = c.step(&q, &v, &mut cmd);
        c.servo_targets(&q, &v, &cmd, &mut q_d, &mut v_d).unwrap();
        if cmd.servo_offset().iter().any(|x| *x != 0.0) {
            with_offset += 1;
            assert!(
                swing,
                "an offset at tick {i} while the foot's contact is active"
            );
        }
    }
    let allocs = allocations() - before;
    println!("{with_offset} ticks with an offset, {allocs} allocations");
    assert!(with_offset > 900);
    assert_eq!(allocs, 0, "allocations in 2,000 ticks with servo feedback");
}
