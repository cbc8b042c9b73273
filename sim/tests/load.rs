//! TALOS reduced and G1 load into MuJoCo and match our model: sizes, mass, joints, frames, motors.

mod common;

use std::collections::HashSet;

use common::{robot_file, G1_29DOF, TALOS_REDUCED};
use mujoco_rs::prelude::*;
use wbc_runtime::model::Root;
use wbc_sim::convention::Convention;
use wbc_sim::load::{urdf_spec, LoadOptions, FLOOR, FREE_JOINT};

fn check_robot(rel: &str, nq: usize, nv: usize, mass: f64) {
    let (ours, mj) = common::pair(rel, &LoadOptions::default());
    let f = mj.ffi();
    assert_eq!(
        (f.nq as usize, f.nv as usize),
        (nq, nv),
        "{rel}: MuJoCo nq, nv"
    );
    assert_eq!((ours.nq(), ours.nv()), (nq, nv), "{rel}: our nq, nv");

    let mj_mass: f64 = mj.body_mass().iter().sum();
    assert!(
        (mj_mass - ours.mass()).abs() < 1e-9,
        "{rel}: mass {mj_mass} vs ours {}",
        ours.mass()
    );
    assert!(
        (mj_mass - mass).abs() < 0.005,
        "{rel}: mass {mj_mass}, expected ≈ {mass}"
    );
    let root = mj
        .name_to_id(MjtObjBase::mjOBJ_BODY, &ours.bodies[0].name)
        .unwrap();
    assert!((mj.body_subtreemass()[root] - ours.mass()).abs() < 1e-9);

    // Joints: each of ours names exactly one MuJoCo one-DoF joint, and nothing is left over.
    let conv = Convention::new(&ours, &mj).expect("joints match by name");
    let ids: HashSet<usize> = (0..ours.nj()).map(|k| conv.mj_joint(k)).collect();
    assert_eq!(ids.len(), ours.nj());
    for k in 0..ours.nj() {
        let name = mj
            .id_to_name(MjtObjBase::mjOBJ_JOINT, conv.mj_joint(k))
            .unwrap();
        assert_eq!(name, ours.joint(k).name);
    }
    assert_eq!(f.njnt as usize, ours.nj() + 1, "one free joint plus ours");
    let free = mj.name_to_id(MjtObjBase::mjOBJ_JOINT, FREE_JOINT).unwrap();
    assert_eq!(mj.jnt_type()[free], MjtJoint::mjJNT_FREE);
    assert_eq!((mj.jnt_qposadr()[free], mj.jnt_dofadr()[free]), (0, 0));

    // Every URDF link, fixed ones included, stays a MuJoCo body.
    assert_eq!(
        f.nbody as usize,
        ours.frames.len() + 1,
        "world + one body per URDF link"
    );
    for frame in &ours.frames {
        assert!(
            mj.name_to_id(MjtObjBase::mjOBJ_BODY, &frame.name).is_some(),
            "{}",
            frame.name
        );
    }

    // One torque motor per joint, ranges ± URDF effort.
    assert_eq!(f.nu as usize, ours.nj());
    let mut driven = HashSet::new();
    for a in 0..f.nu as usize {
        let k = conv.actuator_joint(a).expect("joint transmission");
        assert!(driven.insert(k));
        assert_eq!(mj.actuator_gear()[a][0], 1.0);
        let effort = ours.joint(k).limits.effort.expect("URDF effort");
        assert_eq!(
            mj.actuator_ctrlrange()[a],
            [-effort, effort],
            "{}",
            ours.joint(k).name
        );
        assert_eq!(mj.actuator_forcerange()[a], [-effort, effort]);
    }

    // No armature; a floor.
    assert!(mj.dof_armature().iter().all(|&a| a == 0.0));
    assert!(mj.name_to_id(MjtObjBase::mjOBJ_GEOM, FLOOR).is_some());
}

#[test]
fn talos_reduced_loads_and_matches() {
    check_robot(TALOS_REDUCED, 39, 38, 90.27);
}

#[test]
fn g1_loads_and_matches() {
    check_robot(G1_29DOF, 36, 35, 33.34);
}

#[test]
fn fixed_root_has_joints_only() {
    let options = LoadOptions {
        root: Root::Fixed,
        ..LoadOptions::dynamics_only()
    };
    let (ours, mj) = common::pair(TALOS_REDUCED, &options);
    assert_eq!((mj.ffi().nq, mj.ffi().nv), (32, 32));
    Convention::new(&ours, &mj).expect("joints match");
    assert_eq!(mj.ffi().nu, 0);
    assert!(mj.name_to_id(MjtObjBase::mjOBJ_GEOM, FLOOR).is_none());
}

/// URDF `<dynamics damping friction>` become joint damping and frictionloss (passive and
/// constraint forces, not part of qfrc_bias).
#[test]
fn urdf_dynamics_become_damping_and_frictionloss() {
    let path = robot_file(TALOS_REDUCED);
    let robot = urdf_rs::read_file(&path).unwrap();
    let (_, mj) = common::pair(TALOS_REDUCED, &LoadOptions::dynamics_only());
    let mut seen = 0;
    for j in robot
        .joints
        .iter()
        .filter(|j| j.joint_type == urdf_rs::JointType::Revolute)
    {
        let id = mj.name_to_id(MjtObjBase::mjOBJ_JOINT, &j.name).unwrap();
        let dof = mj.jnt_dofadr()[id] as usize;
        let (damping, friction) = j
            .dynamics
            .as_ref()
            .map_or((0.0, 0.0), |d| (d.damping, d.friction));
        assert_eq!(mj.dof_damping()[dof], damping, "{}", j.name);
        assert_eq!(mj.dof_frictionloss()[dof], friction, "{}", j.name);
        seen += (damping > 0.0) as usize;
    }
    assert_eq!(seen, 20, "TALOS: 20 joints with damping, 12 without");

    let ideal = LoadOptions {
        joint_damping_friction: false,
        ..LoadOptions::dynamics_only()
    };
    let (_, mj) = common::pair(TALOS_REDUCED, &ideal);
    assert!(mj
        .dof_damping()
        .iter()
        .chain(mj.dof_frictionloss())
        .all(|&x| x == 0.0));
}

/// Mesh files resolve to absolute paths, one mesh per distinct (file, scale) (TALOS has two
/// `base_link_collision.STL` in different folders; its left and right arms share files mirrored
/// by `scale`).
#[test]
fn talos_meshes_are_distinct_files() {
    let spec = urdf_spec(robot_file(TALOS_REDUCED), &LoadOptions::default()).unwrap();
    let meshes: Vec<(String, String)> = spec
        .mesh_iter()
        .map(|m| (m.file().to_string(), format!("{:?}", m.scale())))
        .collect();
    let names: HashSet<String> = spec.mesh_iter().map(|m| m.name().to_string()).collect();
    assert_eq!(names.len(), meshes.len());
    let distinct: HashSet<&(String, String)> = meshes.iter().collect();
    assert_eq!(distinct.len(), meshes.len(), "one mesh per file and scale");
    for (f, _) in &meshes {
        let path = std::path::Path::new(f);
        assert!(path.is_absolute() && path.is_file(), "{f}");
    }
    let base_link: HashSet<&String> = meshes
        .iter()
        .map(|(f, _)| f)
        .filter(|f| f.ends_with("/base_link_collision.STL"))
        .collect();
    assert_eq!(base_link.len(), 2, "{base_link:?}");
}

#[test]
fn saves_mjcf() {
    let out = std::env::temp_dir().join(format!("wbc-sim-talos-{}.xml", std::process::id()));
    let options = LoadOptions {
        save_xml: Some(out.clone()),
        ..LoadOptions::dynamics_only()
    };
    common::pair(TALOS_REDUCED, &options);
    let xml = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_file(&out).ok();
    assert!(xml.contains("<body name=\"left_sole_link\""));
    assert!(xml.contains(FREE_JOINT));
}
