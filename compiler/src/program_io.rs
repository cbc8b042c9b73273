//! Program ↔ JSON. `serde_json` writes non-finite numbers as `null` and cannot read them back;
//! the unbounded values of a program (`fmax`, torque, position and velocity bounds) are
//! therefore written as `null` and read back as the infinity their field means.

use serde_json::Value;
use wbc_runtime::program::Program;

/// Placeholders for `null` while deserialising: `+∞` and `−∞` fields.
const POS: f64 = 1.234_567_890_123e300;
const NEG: f64 = -POS;

/// Fields whose `null` means `+∞` or `−∞`.
fn sign_of(key: &str) -> Option<f64> {
    match key {
        "fmax" | "torque_upper" | "q_upper" | "v_max" | "upper" | "velocity" => Some(POS),
        "torque_lower" | "q_lower" | "lower" => Some(NEG),
        _ => None,
    }
}

/// The program as pretty-printed JSON (infinities as `null`).
pub fn to_json(p: &Program) -> serde_json::Result<String> {
    serde_json::to_string_pretty(p)
}

fn fill(v: &mut Value) {
    match v {
        Value::Object(map) => {
            for (k, x) in map.iter_mut() {
                match (sign_of(k), x) {
                    (Some(s), x @ Value::Null) => *x = s.into(),
                    (Some(s), Value::Array(a)) => {
                        for e in a.iter_mut().filter(|e| e.is_null()) {
                            *e = s.into();
                        }
                    }
                    (_, x) => fill(x),
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(fill),
        _ => {}
    }
}

fn restore(x: &mut f64) {
    if *x == POS {
        *x = f64::INFINITY;
    } else if *x == NEG {
        *x = f64::NEG_INFINITY;
    }
}

/// Reads a program written by [`to_json`].
pub fn from_json(text: &str) -> serde_json::Result<Program> {
    let mut v: Value = serde_json::from_str(text)?;
    fill(&mut v);
    let mut p: Program = serde_json::from_value(v)?;
    for c in &mut p.contacts {
        restore(&mut c.fmax);
    }
    let l = &mut p.limits;
    for x in l
        .torque_lower
        .iter_mut()
        .chain(&mut l.torque_upper)
        .chain(&mut l.q_lower)
        .chain(&mut l.q_upper)
        .chain(&mut l.v_max)
    {
        restore(x);
    }
    for b in &mut p.model.bodies {
        if let Some(j) = &mut b.joint {
            restore(&mut j.limits.lower);
            restore(&mut j.limits.upper);
            restore(&mut j.limits.velocity);
        }
    }
    Ok(p)
}
