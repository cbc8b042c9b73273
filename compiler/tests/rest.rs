//! The compiler's rest model (`wbc_compiler::rest`) against the runtime: the generalized gravity
//! forces equal the runtime's `g(q)`, and the initial state stands on `z = 0`.

use wbc_compiler::compile::compile_file;
use wbc_compiler::rest::{gravity_torques, initial_state};
use wbc_runtime::dynamics::{compute_all, Data};
use wbc_spec::SourceMap;

#[test]
fn gravity_torques_are_the_runtimes_and_the_feet_touch_the_ground() {
    for name in [
        "talos_balance",
        "g1_balance",
        "talos_four_forces",
        "g1_single_support",
    ] {
        let path = format!("../examples/{name}.toml");
        let mut sources = SourceMap::new();
        let spec = wbc_spec::load(&path, &mut sources).unwrap().0;
        let (p, _) = compile_file(&path, &mut sources).unwrap();
        let s = initial_state(&spec, &p);
        let m = &p.model;
        let mut data = Data::new(m);
        compute_all(m, &mut data, &s.q, &s.v);
        let g = gravity_torques(m, &s.q);
        for (k, gk) in g.iter().enumerate() {
            let want = data.gravity[m.joint_v_index(k)];
            assert!(
                (gk - want).abs() < 1e-9 * want.abs().max(1.0),
                "{name}: joint {} g = {gk}, runtime {want}",
                m.joint(k).name
            );
        }
        // The lowest active contact point is on the ground, and the posture is the reference.
        let z = p
            .contacts
            .iter()
            .filter(|c| c.active)
            .map(|c| m.frame_placement_at(&s.q, c.frame).trans.z)
            .fold(f64::INFINITY, f64::min);
        assert!(z.abs() < 1e-12, "{name}: lowest contact at z = {z}");
        assert!(s.set_by.iter().any(Option::is_some), "{name}");
        assert!(s.v.iter().all(|&x| x == 0.0));
    }
}
