//! Runs one dynamics algorithm in a loop (for profiling with callgrind or perf).
use wbc_compiler::robots::Robot;
use wbc_runtime::dynamics::{self as dyn_, Data, Reference};
fn main() {
    let algo = std::env::args().nth(1).unwrap_or_else(|| "crba".into());
    let n: usize = std::env::args()
        .nth(2)
        .map_or(10_000, |s| s.parse().unwrap());
    let robot = Robot::Talos;
    let model =
        wbc_compiler::urdf::load_model(robot.urdf(), wbc_runtime::model::Root::FreeFlyer).unwrap();
    let mut d = Data::new(&model);
    let mut q = model.neutral();
    for (i, x) in q[7..].iter_mut().enumerate() {
        *x = (i as f64 * 0.37).sin();
    }
    let v: Vec<f64> = (0..model.nv()).map(|i| (i as f64 * 0.11).cos()).collect();
    let frames: Vec<usize> = robot
        .end_effectors()
        .iter()
        .map(|f| model.frame_index(f).unwrap())
        .collect();
    let mut jac = vec![0.0; 6 * model.nv()];
    let t = std::time::Instant::now();
    let mut s = 0.0;
    for _ in 0..n {
        match algo.as_str() {
            "crba" => s += dyn_::crba(&model, &mut d, &q)[1],
            "rnea" => s += dyn_::rnea(&model, &mut d, &q, &v, &v)[1],
            "all" => {
                dyn_::compute_all(&model, &mut d, &q, &v);
                s += d.nonlinear[1]
            }
            "jac" => {
                dyn_::forward_placements(&model, &mut d, &q);
                for &f in &frames {
                    dyn_::frame_jacobian(&model, &d, f, Reference::WorldAligned, &mut jac);
                    s += jac[3];
                }
            }
            _ => panic!("algo"),
        }
    }
    println!(
        "{algo}: {:.3} µs/call ({s})",
        t.elapsed().as_secs_f64() * 1e6 / n as f64
    );
}
