//! The two-resistor motor thermal model (docs/method.md §6): steady state against the closed-form
//! `τmct`, the exact discretisation against the analytic two-pole step response and a fine RK4,
//! time-to-`Tmax` against simulation, the heat balance, and bad input. The per-joint model of a
//! program (`ThermalModel`) is tested on a compiled program in `tests/thermal_model.rs`.

use wbc_runtime::thermal::{MotorThermal, ThermalError, ThermalState};

/// A knee-class motor (the numbers of `examples/talos_thermal.toml`'s first motor).
fn knee() -> MotorThermal {
    MotorThermal {
        c1: 10.0,
        c2: 300.0,
        r1: 1.2,
        r2: 3.0,
        re: 0.35,
        k: 16.0,
        t_max: 125.0,
        t_air: 25.0,
    }
}

/// A small motor with a fast winding and close time constants.
fn small() -> MotorThermal {
    MotorThermal {
        c1: 2.5,
        c2: 40.0,
        r1: 2.9,
        r2: 5.4,
        re: 1.1,
        k: 3.2,
        t_max: 155.0,
        t_air: 30.0,
    }
}

fn motors() -> [MotorThermal; 3] {
    let mut close = small();
    // Nearly equal time constants: C1 R1 ≈ C2 (R1 ∥ R2)-ish.
    close.c1 = 20.0;
    close.c2 = 21.0;
    [knee(), small(), close]
}

/// Eigenvalues of `A` by the textbook quadratic formula (independent of the crate's).
fn eig(m: &MotorThermal) -> (f64, f64) {
    let a = 1.0 / (m.c1 * m.r1);
    let c = 1.0 / (m.c2 * m.r1);
    let d = (1.0 / m.r1 + 1.0 / m.r2) / m.c2;
    let tr = -(a + d);
    let det = a * d - a * c;
    let s = (tr * tr - 4.0 * det).sqrt();
    ((tr + s) / 2.0, (tr - s) / 2.0)
}

/// The analytic step response from ambient to heat `q`: `y_i(t) = y*_i + α_i e^{λ1 t} +
/// β_i e^{λ2 t}` with `y(0) = 0`, `ẏ1(0) = q/C1`, `ẏ2(0) = 0`.
fn two_pole(m: &MotorThermal, q: f64, t: f64) -> [f64; 2] {
    let (l1, l2) = eig(m);
    let ys = [q * (m.r1 + m.r2), q * m.r2];
    let d0 = [q / m.c1, 0.0];
    let mut out = [0.0; 2];
    for i in 0..2 {
        // α + β = −y*, λ1 α + λ2 β = ẏ(0).
        let alpha = (d0[i] + l2 * ys[i]) / (l1 - l2);
        let beta = -ys[i] - alpha;
        out[i] = m.t_air + ys[i] + alpha * (l1 * t).exp() + beta * (l2 * t).exp();
    }
    out
}

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale
}

#[test]
fn steady_state_at_tau_mct_is_t_max() {
    for m in motors() {
        m.validate().unwrap();
        let mct = m.tau_mct();
        // Closed form of eq. 16.
        let want = m.k * ((m.t_max - m.t_air) / (m.re * (m.r1 + m.r2))).sqrt();
        assert!(rel(mct, want, want) < 1e-12, "{mct} vs {want}");
        let ss = m.steady_state(mct);
        assert!(rel(ss[0], m.t_max, m.t_max) < 1e-9, "{ss:?}");
        // The steady state of A y + b Q = 0 by Cramer's rule.
        let q = m.heat(mct);
        let a = m.system();
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        let b = [-q / m.c1, 0.0];
        let y1 = (b[0] * a[1][1] - a[0][1] * b[1]) / det;
        let y2 = (a[0][0] * b[1] - b[0] * a[1][0]) / det;
        assert!(rel(m.t_air + y1, m.t_max, m.t_max) < 1e-9);
        assert!(rel(m.t_air + y2, ss[1], ss[1]) < 1e-9);
        // And where the exact update goes after a very long time.
        let (slow, _) = m.eigenvalues();
        let far = m.evolve([m.t_air; 2], mct, 60.0 / -slow);
        assert!(rel(far[0], m.t_max, m.t_max) < 1e-9, "{far:?}");
        // Time to t_max at exactly τmct is infinite (asymptotic), just above it is finite.
        assert!(m.time_to_t_max([m.t_air; 2], mct).is_infinite());
        assert!(m.time_to_t_max([m.t_air; 2], 1.001 * mct).is_finite());
    }
}

#[test]
fn eigenvalues_match_the_quadratic_formula() {
    for m in motors() {
        let (s, f) = m.eigenvalues();
        let (l1, l2) = eig(&m);
        assert!(f < s && s < 0.0);
        assert!(rel(s, l1, l1.abs()) < 1e-12, "{s} vs {l1}");
        assert!(rel(f, l2, l2.abs()) < 1e-12, "{f} vs {l2}");
    }
}

#[test]
fn step_response_matches_the_two_pole_solution() {
    for m in motors() {
        let tau = 1.3 * m.tau_mct();
        let q = m.heat(tau);
        let scale = q * (m.r1 + m.r2);
        // Exact update at arbitrary times straight from ambient.
        for i in 0..200 {
            let t = 0.37 * (i as f64).powf(1.7);
            let got = m.evolve([m.t_air; 2], tau, t);
            let want = two_pole(&m, q, t);
            for k in 0..2 {
                assert!(
                    rel(got[k], want[k], scale) < 1e-9,
                    "t = {t}: {got:?} vs {want:?}"
                );
            }
        }
        // A thermal state stepped at 1 kHz for 2000 s, checked every 10 s.
        let dt = 1e-3;
        let mut s = ThermalState::new(m, dt).unwrap();
        let mut worst = 0.0f64;
        for n in 1..=2_000_000u64 {
            s.step(tau, dt);
            if n % 10_000 == 0 {
                let want = two_pole(&m, q, n as f64 * dt);
                worst = worst
                    .max(rel(s.t1, want[0], scale))
                    .max(rel(s.t2, want[1], scale));
            }
        }
        assert!(worst < 1e-9, "stepped vs analytic: {worst:e}");
    }
}

/// One RK4 step of the continuous model.
fn rk4(m: &MotorThermal, t: [f64; 2], tau: f64, h: f64) -> [f64; 2] {
    let f = |t: [f64; 2]| {
        let flow = (t[0] - t[1]) / m.r1;
        [
            (m.heat(tau) - flow) / m.c1,
            (flow - (t[1] - m.t_air) / m.r2) / m.c2,
        ]
    };
    let add = |a: [f64; 2], b: [f64; 2], s: f64| [a[0] + s * b[0], a[1] + s * b[1]];
    let k1 = f(t);
    let k2 = f(add(t, k1, h / 2.0));
    let k3 = f(add(t, k2, h / 2.0));
    let k4 = f(add(t, k3, h));
    [
        t[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        t[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
    ]
}

#[test]
fn exact_update_matches_fine_rk4() {
    for m in motors() {
        let dt = 0.01;
        let sub = 100;
        let mut s = ThermalState::new(m, dt).unwrap();
        let mut r = [m.t_air; 2];
        let mct = m.tau_mct();
        let scale = m.t_max - m.t_air;
        let mut worst = 0.0f64;
        for n in 0..60_000 {
            // A torque that changes every tick: bursts above τmct, rests, sign changes.
            let t = n as f64 * dt;
            let tau = mct * (1.6 * (0.05 * t).sin() + 0.4 * (1.3 * t).cos());
            s.step(tau, dt);
            for _ in 0..sub {
                r = rk4(&m, r, tau, dt / sub as f64);
            }
            worst = worst
                .max(rel(s.t1, r[0], scale))
                .max(rel(s.t2, r[1], scale));
        }
        assert!(worst < 1e-9, "exact vs RK4: {worst:e}");
    }
}

#[test]
fn steps_compose() {
    // Φ(dt)^n = Φ(n dt): 1000 steps of 1 ms equal one step of 1 s, from a hot state.
    for m in motors() {
        let tau = 0.8 * m.tau_mct();
        let mut a = ThermalState::new(m, 1e-3).unwrap();
        a.t1 = 110.0;
        a.t2 = 70.0;
        let mut b = a;
        for _ in 0..1000 {
            a.step(tau, 1e-3);
        }
        b.step(tau, 1.0);
        assert!(rel(a.t1, b.t1, 100.0) < 1e-12 && rel(a.t2, b.t2, 100.0) < 1e-12);
        // A step with another dt than the constructed one, then back.
        b.step(tau, 1e-3);
        assert_eq!(b.discrete().dt, 1e-3);
        // dt ≤ 0 or NaN leaves the state alone.
        let before = b;
        b.step(tau, 0.0);
        b.step(tau, -1.0);
        b.step(tau, f64::NAN);
        assert_eq!(b, before);
    }
}

#[test]
fn time_to_t_max_agrees_with_simulation() {
    for m in motors() {
        for factor in [1.05, 1.5, 3.0, 10.0] {
            let tau = factor * m.tau_mct();
            let th = m.time_to_t_max([m.t_air; 2], tau);
            assert!(th.is_finite() && th > 0.0, "{factor}: {th}");
            let at = m.evolve([m.t_air; 2], tau, th);
            assert!(rel(at[0], m.t_max, m.t_max) < 1e-9, "{at:?}");
            // Stepping at 1 ms crosses t_max in the tick that contains th.
            let dt = 1e-3;
            let mut s = ThermalState::new(m, dt).unwrap();
            let mut n = 0u64;
            while s.t1 < m.t_max {
                s.step(tau, dt);
                n += 1;
            }
            let crossed = n as f64 * dt;
            assert!(
                crossed >= th - 1e-9 && crossed < th + dt + 1e-9,
                "{crossed} vs {th}"
            );
            // From a warm state the time is shorter, and consistent with the state's method.
            let mut warm = ThermalState::new(m, dt).unwrap();
            warm.t1 = m.t_air + 0.5 * (m.t_max - m.t_air);
            warm.t2 = m.t_air + 0.3 * (m.t_max - m.t_air);
            let tw = warm.time_to_t_max(tau);
            assert!(tw < th);
            let at = m.evolve([warm.t1, warm.t2], tau, tw);
            assert!(rel(at[0], m.t_max, m.t_max) < 1e-9);
        }
        // Below τmct from ambient: never; already at t_max: now.
        assert!(m
            .time_to_t_max([m.t_air; 2], 0.9 * m.tau_mct())
            .is_infinite());
        assert_eq!(m.time_to_t_max([m.t_max, m.t_air], 0.0), 0.0);
    }
}

#[test]
fn time_to_t_max_finds_an_overshoot() {
    // A hot housing and a cooler core with no torque: the core warms up toward the housing
    // before everything cools down, and crosses t_max on the way although the steady state is
    // ambient.
    let m = knee();
    let state = [100.0, 124.9 + 60.0];
    let t = m.time_to_t_max(state, 0.0);
    assert!(t.is_finite() && t > 0.0, "{t}");
    let at = m.evolve(state, 0.0, t);
    assert!(rel(at[0], m.t_max, m.t_max) < 1e-9, "{at:?}");
    // The first crossing: just before it the core is below t_max.
    assert!(m.evolve(state, 0.0, 0.999 * t)[0] < m.t_max);
    // A housing not hot enough: the core peaks below t_max, never reaches it.
    assert!(m.time_to_t_max([100.0, 120.0], 0.0).is_infinite());
}

#[test]
fn heat_balance() {
    for m in motors() {
        let tau = 0.7 * m.tau_mct();
        let q = m.heat(tau);
        // Steady state: heat in = core→housing flow = housing→air flow.
        let [t1, t2] = m.steady_state(tau);
        let through = (t1 - t2) / m.r1;
        let out = (t2 - m.t_air) / m.r2;
        assert!(rel(through, q, q) < 1e-12 && rel(out, q, q) < 1e-12);
        // Transient: Q t = C1 ΔT1 + C2 ΔT2 + ∫ (T2 − Tair)/R2 dt (Simpson on the exact solution).
        let t_end = 500.0;
        let n = 20_000;
        let h = t_end / n as f64;
        let mut integral = 0.0;
        for i in 0..=n {
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let y = m.evolve([m.t_air; 2], tau, i as f64 * h);
            integral += w * (y[1] - m.t_air) / m.r2;
        }
        integral *= h / 3.0;
        let end = m.evolve([m.t_air; 2], tau, t_end);
        let stored = m.c1 * (end[0] - m.t_air) + m.c2 * (end[1] - m.t_air);
        let heat_in = q * t_end;
        assert!(
            rel(stored + integral, heat_in, heat_in) < 1e-9,
            "{} vs {heat_in}",
            stored + integral
        );
    }
}

#[test]
fn bad_parameters_are_refused() {
    let mut m = knee();
    m.c2 = 0.0;
    assert_eq!(
        m.validate(),
        Err(ThermalError::NotPositive {
            name: "c2",
            value: 0.0
        })
    );
    let mut m = knee();
    m.r1 = f64::NAN;
    assert!(matches!(
        m.validate(),
        Err(ThermalError::NotPositive { name: "r1", .. })
    ));
    let mut m = knee();
    m.t_max = m.t_air;
    assert!(matches!(
        m.validate(),
        Err(ThermalError::Temperatures { .. })
    ));
    assert!(ThermalState::new(m, 1e-3).is_err());
    assert!(ThermalState::new(knee(), 0.0).is_err());
    let e = ThermalState::new(knee(), -1.0).unwrap_err();
    assert!(e.to_string().contains("dt"), "{e}");
}
