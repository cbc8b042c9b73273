//! Prints the model built from a URDF: bodies, joints and frames.
fn main() {
    let path = std::env::args().nth(1).expect("usage: model_info URDF");
    let m = wbc_compiler::urdf::load_model(&path, wbc_runtime::model::Root::FreeFlyer)
        .unwrap_or_else(|e| panic!("{e}"));
    println!(
        "nq={} nv={} nj={} mass={:.4} frames={}",
        m.nq(),
        m.nv(),
        m.nj(),
        m.mass(),
        m.frames.len()
    );
    for (i, b) in m.bodies.iter().enumerate() {
        println!(
            "{i:3} {:30} parent={:?} joint={:?}",
            b.name,
            b.parent,
            b.joint.as_ref().map(|j| (&j.name, j.limits.effort))
        );
    }
}
