//! Robustness studies of a scenario: how far each factor alone can go before the robot falls
//! (bisection), and how often it stands or walks on plants drawn at a realistic level
//! (Monte-Carlo), in parallel over the machine's cores.
//!
//! A run *survives* when it reaches the scenario's end without a fall
//! ([`crate::scenario::FallDetection`]); the scenario's other criteria are not judged here.
//!
//! The realistic level ([`RealisticLevel`], stated in `docs/robustness.md`): every link's mass
//! ±10 % and CoM ±1 cm (independent draws per link and axis), unmodelled armature 0.01–0.1 kg m²
//! and Coulomb friction 0–1 N m per joint, 2 ms sensor-to-actuation delay, gyro σ 0.005 rad/s,
//! accelerometer σ 0.05 m/s², encoders of 14 bits per turn (joint rates from their differences,
//! low-passed over 5 ms), the state estimator in the loop.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use wbc_runtime::program::Program;

use crate::model_error::Draw;
use crate::run::{run, RunError};
use crate::scenario::{Push, Scenario};
use crate::sensors::SensorSpec;

/// A factor of the bisection, applied alone on top of the scenario as written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Factor {
    /// Every link's mass and inertia × (1 + level).
    MassError,
    /// Every link's CoM shifted forward (its frame's x) by level (m).
    ComOffset,
    /// Sensor-to-actuation delay (s), rounded to ticks.
    Delay,
    /// Gyro white noise σ (rad/s), estimator in the loop.
    GyroNoise,
    /// Accelerometer white noise σ (m/s²), estimator in the loop.
    AccelNoise,
    /// Encoder resolution: level = bits removed from 20 bits per turn (the largest tolerated
    /// level gives the fewest bits that still work), estimator in the loop.
    EncoderBits,
    /// Unmodelled Coulomb friction added to every joint (N m).
    Friction,
    /// Sideways push on the base for 0.1 s at t = 1 s: level = impulse (N s).
    PushImpulse,
}

impl Factor {
    /// Every factor, in the order of the tables.
    pub const ALL: [Factor; 8] = [
        Factor::MassError,
        Factor::ComOffset,
        Factor::Delay,
        Factor::GyroNoise,
        Factor::AccelNoise,
        Factor::EncoderBits,
        Factor::Friction,
        Factor::PushImpulse,
    ];

    /// Name on the command line and in tables.
    pub fn name(self) -> &'static str {
        match self {
            Factor::MassError => "mass_error",
            Factor::ComOffset => "com_offset",
            Factor::Delay => "delay",
            Factor::GyroNoise => "gyro_noise",
            Factor::AccelNoise => "accel_noise",
            Factor::EncoderBits => "encoder_bits",
            Factor::Friction => "friction",
            Factor::PushImpulse => "push_impulse",
        }
    }

    /// The factor of `name`.
    pub fn parse(name: &str) -> Option<Factor> {
        Factor::ALL.into_iter().find(|f| f.name() == name)
    }

    /// Search interval `[0, max]` and resolution of the bisection.
    fn search(self) -> (f64, f64) {
        match self {
            Factor::MassError => (1.0, 0.01),
            Factor::ComOffset => (0.1, 0.002),
            Factor::Delay => (0.1, 0.001),
            Factor::GyroNoise => (1.0, 0.005),
            Factor::AccelNoise => (5.0, 0.05),
            Factor::EncoderBits => (16.0, 1.0),
            Factor::Friction => (20.0, 0.25),
            Factor::PushImpulse => (100.0, 1.0),
        }
    }

    /// How a level reads in a table.
    pub fn format(self, level: f64) -> String {
        match self {
            Factor::MassError => format!("+{:.0} %", level * 100.0),
            Factor::ComOffset => format!("{:.1} cm", level * 100.0),
            Factor::Delay => format!("{:.0} ms", level * 1e3),
            Factor::GyroNoise => format!("σ {level:.3} rad/s"),
            Factor::AccelNoise => format!("σ {level:.2} m/s²"),
            Factor::EncoderBits => format!("{:.0} bits/turn", 20.0 - level),
            Factor::Friction => format!("{level:.2} N m"),
            Factor::PushImpulse => format!("{level:.0} N s"),
        }
    }

    /// `base` with this factor at `level` (and nothing else changed but what the factor needs:
    /// the sensor factors add `[sensors]` with the estimator if the scenario has none).
    pub fn apply(self, base: &Scenario, program: &Program, level: f64) -> Scenario {
        let mut s = base.clone();
        s.push_search = None;
        // A scenario without sensors gets them exact, with the realistic level's 5 ms low-pass
        // on the joint rates (what a robot with counting encoders runs).
        let sensors = |s: &mut Scenario| -> SensorSpec {
            s.sensors.clone().unwrap_or(SensorSpec {
                velocity_filter: RealisticLevel::default().velocity_filter,
                ..SensorSpec::default()
            })
        };
        match self {
            Factor::MassError => s.plant.error.mass_scale = Some(Draw::Value(1.0 + level)),
            Factor::ComOffset => {
                s.plant.error.com_shift =
                    Some([Draw::Value(level), Draw::Value(0.0), Draw::Value(0.0)])
            }
            Factor::Delay => {
                let mut x = sensors(&mut s);
                x.delay = (level / program.dt).round() as usize;
                if s.sensors.is_none() {
                    // The delay alone: the true state, late.
                    x.estimator = false;
                }
                s.sensors = Some(x);
            }
            Factor::GyroNoise => {
                let mut x = sensors(&mut s);
                x.gyro_noise = level;
                x.estimator = true;
                s.sensors = Some(x);
            }
            Factor::AccelNoise => {
                let mut x = sensors(&mut s);
                x.accel_noise = level;
                x.estimator = true;
                s.sensors = Some(x);
            }
            Factor::EncoderBits => {
                let mut x = sensors(&mut s);
                x.encoder_bits = (20.0 - level).round().max(1.0) as u32;
                x.estimator = true;
                s.sensors = Some(x);
            }
            Factor::Friction => s.plant.error.frictionloss = Some(Draw::Value(level)),
            Factor::PushImpulse => s.push.push(Push {
                body: None,
                start: 1.0,
                duration: 0.1,
                force: [0.0, level / 0.1, 0.0],
            }),
        }
        s
    }
}

/// Whether `scenario` runs to its end without a fall, and the fall's reason if not.
pub fn survives(scenario: &Scenario, program: &Program) -> Result<Option<String>, RunError> {
    let rec = run(scenario, program)?;
    Ok(rec.fall.map(|(t, why)| format!("fell at {t:.3} s: {why}")))
}

/// The bisection of one factor.
#[derive(Clone, Debug)]
pub struct Tolerance {
    /// The factor.
    pub factor: Factor,
    /// Largest level survived (the search's upper end if it never fell).
    pub tolerated: f64,
    /// Smallest level that fell, if any, with the reason.
    pub failed: Option<(f64, String)>,
    /// Runs.
    pub trials: usize,
}

/// Bisection of `factor` on `scenario`: the largest level in `[0, max]` survived, to the
/// factor's resolution (the survival is taken to be monotone in the level).
pub fn bisect(
    scenario: &Scenario,
    program: &Program,
    factor: Factor,
) -> Result<Tolerance, RunError> {
    let (max, resolution) = factor.search();
    let mut trials = 1;
    let top = survives(&factor.apply(scenario, program, max), program)?;
    let Some(why) = top else {
        return Ok(Tolerance {
            factor,
            tolerated: max,
            failed: None,
            trials,
        });
    };
    let (mut lo, mut hi, mut fail) = (0.0, max, why);
    while hi - lo > resolution {
        let mid = if factor == Factor::EncoderBits || factor == Factor::Delay {
            // Whole bits and whole ticks: round the midpoint to the resolution's grid.
            ((lo + hi) / 2.0 / resolution).round() * resolution
        } else {
            (lo + hi) / 2.0
        };
        if mid <= lo || mid >= hi {
            break;
        }
        trials += 1;
        match survives(&factor.apply(scenario, program, mid), program)? {
            None => lo = mid,
            Some(why) => {
                hi = mid;
                fail = why;
            }
        }
    }
    Ok(Tolerance {
        factor,
        tolerated: lo,
        failed: Some((hi, fail)),
        trials,
    })
}

/// The realistic level of the Monte-Carlo batch (module docs).
#[derive(Clone, Debug)]
pub struct RealisticLevel {
    /// Half-range of each link's mass factor around 1.
    pub mass: f64,
    /// Half-range of each link's CoM shift per axis (m).
    pub com: f64,
    /// Unmodelled armature range (kg m²).
    pub armature: [f64; 2],
    /// Unmodelled Coulomb friction range (N m).
    pub friction: [f64; 2],
    /// Sensor-to-actuation delay (s).
    pub delay: f64,
    /// Gyro σ (rad/s).
    pub gyro_noise: f64,
    /// Accelerometer σ (m/s²).
    pub accel_noise: f64,
    /// Encoder bits per turn.
    pub encoder_bits: u32,
    /// Low-pass time constant of the joint rates from the encoder counts (s).
    pub velocity_filter: f64,
}

impl Default for RealisticLevel {
    fn default() -> Self {
        RealisticLevel {
            mass: 0.1,
            com: 0.01,
            armature: [0.01, 0.1],
            friction: [0.0, 1.0],
            delay: 0.002,
            gyro_noise: 0.005,
            accel_noise: 0.05,
            encoder_bits: 14,
            velocity_filter: 0.005,
        }
    }
}

impl RealisticLevel {
    /// `base` on a plant drawn from `seed`: the model errors added to the scenario's plant (its
    /// own `[plant.error]` ranges replaced), the sensors at this level with the estimator.
    pub fn draw(&self, base: &Scenario, program: &Program, seed: u64) -> Scenario {
        let mut s = base.clone();
        s.push_search = None;
        let e = &mut s.plant.error;
        e.seed = seed;
        e.mass_scale = Some(Draw::Range([1.0 - self.mass, 1.0 + self.mass]));
        let c = Draw::Range([-self.com, self.com]);
        e.com_shift = Some([c, c, c]);
        e.armature = Some(Draw::Range(self.armature));
        e.frictionloss = Some(Draw::Range(self.friction));
        s.sensors = Some(SensorSpec {
            seed,
            delay: (self.delay / program.dt).round() as usize,
            encoder_bits: self.encoder_bits,
            velocity_filter: self.velocity_filter,
            gyro_noise: self.gyro_noise,
            accel_noise: self.accel_noise,
            estimator: true,
            ..base.sensors.clone().unwrap_or_default()
        });
        s
    }
}

/// One run of a batch.
#[derive(Clone, Debug)]
pub struct BatchRun {
    /// Its seed.
    pub seed: u64,
    /// `None`: survived; else why not (a fall, or an error of the run).
    pub failure: Option<String>,
    /// Wall time of the run (s).
    pub wall: f64,
}

/// A Monte-Carlo batch.
#[derive(Clone, Debug)]
pub struct Batch {
    /// The runs, by seed.
    pub runs: Vec<BatchRun>,
    /// Threads used.
    pub jobs: usize,
    /// Wall time of the batch (s).
    pub wall: f64,
}

impl Batch {
    /// Runs that survived.
    pub fn successes(&self) -> usize {
        self.runs.iter().filter(|r| r.failure.is_none()).count()
    }

    /// The success rate and its 95 % Wilson score interval.
    pub fn rate(&self) -> (f64, f64, f64) {
        wilson(self.successes(), self.runs.len())
    }
}

/// Success rate `k / n` with its 95 % Wilson score interval `(rate, lo, hi)`.
pub fn wilson(k: usize, n: usize) -> (f64, f64, f64) {
    if n == 0 {
        return (f64::NAN, 0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let z = 1.959964;
    let p = k / n;
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    (p, (centre - half).max(0.0), (centre + half).min(1.0))
}

/// `n` runs of `base` on plants drawn at `level` (seeds `first..first + n`), over `jobs`
/// threads, with a progress line on stderr. A batch from other seeds than the ones a file was
/// tuned on is its validation.
pub fn monte_carlo(
    base: &Scenario,
    program: &Program,
    level: &RealisticLevel,
    (first, n): (u64, usize),
    jobs: usize,
) -> Batch {
    let jobs = jobs.max(1);
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let runs = Mutex::new(Vec::with_capacity(n));
    let start = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::SeqCst);
                if i >= n {
                    break;
                }
                let seed = first + i as u64;
                let t0 = Instant::now();
                let failure = match survives(&level.draw(base, program, seed), program) {
                    Ok(f) => f,
                    Err(e) => Some(format!("run error: {e}")),
                };
                let run = BatchRun {
                    seed,
                    failure,
                    wall: t0.elapsed().as_secs_f64(),
                };
                runs.lock().unwrap_or_else(|p| p.into_inner()).push(run);
                let k = done.fetch_add(1, Ordering::SeqCst) + 1;
                progress(&base.name, k, n, start.elapsed().as_secs_f64());
            });
        }
    });
    eprintln!();
    let mut runs = runs.into_inner().unwrap_or_else(|p| p.into_inner());
    runs.sort_by_key(|r| r.seed);
    Batch {
        runs,
        jobs,
        wall: start.elapsed().as_secs_f64(),
    }
}

/// `name [#####     ] k/n  12.3 s` on one stderr line.
fn progress(name: &str, k: usize, n: usize, elapsed: f64) {
    let width = 30;
    let filled = (k * width).checked_div(n).unwrap_or(width);
    eprint!(
        "\r{name} [{}{}] {k}/{n}  {elapsed:.1} s",
        "#".repeat(filled),
        " ".repeat(width - filled)
    );
}

/// The bisection table of a scenario (markdown).
pub fn tolerance_table(name: &str, rows: &[Tolerance]) -> String {
    let mut s = format!(
        "### {name}: largest level of each factor alone survived\n\n| factor | tolerated | first failing level | runs |\n|---|---|---|---|\n"
    );
    for r in rows {
        let failed = match &r.failed {
            Some((level, why)) => format!("{} ({why})", r.factor.format(*level)),
            None => "none up to the search's end".to_string(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            r.factor.name(),
            r.factor.format(r.tolerated),
            failed,
            r.trials
        );
    }
    s
}

/// The summary page of a batch (markdown): the level, the rate with its interval, the wall
/// time, and every failed run with its reason.
pub fn batch_summary(name: &str, level: &RealisticLevel, batch: &Batch) -> String {
    let (p, lo, hi) = batch.rate();
    let seeds = match (batch.runs.first(), batch.runs.last()) {
        (Some(a), Some(b)) => format!(" (seeds {}–{})", a.seed, b.seed),
        _ => String::new(),
    };
    let mut s = format!(
        "### {name}: Monte-Carlo over {} plants{seeds}\n\n",
        batch.runs.len()
    );
    let _ = writeln!(
        s,
        "Level: link masses ±{:.0} %, link CoMs ±{:.1} cm, armature {}–{} kg m², Coulomb friction \
         {}–{} N m per joint, delay {:.0} ms, gyro σ {} rad/s, accelerometer σ {} m/s², \
         encoders {} bits per turn (rates low-passed over {} ms), estimator in the loop.\n",
        level.mass * 100.0,
        level.com * 100.0,
        level.armature[0],
        level.armature[1],
        level.friction[0],
        level.friction[1],
        level.delay * 1e3,
        level.gyro_noise,
        level.accel_noise,
        level.encoder_bits,
        level.velocity_filter * 1e3
    );
    let _ = writeln!(
        s,
        "Survived {} of {}: {:.1} % (95 % interval {:.1}–{:.1} %). Wall time {:.1} s on {} \
         thread(s), {:.2} s per run.\n",
        batch.successes(),
        batch.runs.len(),
        p * 100.0,
        lo * 100.0,
        hi * 100.0,
        batch.wall,
        batch.jobs,
        batch.runs.iter().map(|r| r.wall).sum::<f64>() / batch.runs.len().max(1) as f64
    );
    let failed: Vec<&BatchRun> = batch.runs.iter().filter(|r| r.failure.is_some()).collect();
    if failed.is_empty() {
        s.push_str("No run failed.\n");
    } else {
        s.push_str("| seed | why |\n|---|---|\n");
        for r in failed {
            let _ = writeln!(s, "| {} | {} |", r.seed, r.failure.as_deref().unwrap_or(""));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_of_all_and_none() {
        let (p, lo, hi) = wilson(100, 100);
        assert_eq!(p, 1.0);
        assert!((lo - 0.963).abs() < 1e-3 && hi == 1.0, "{lo}");
        let (p, lo, hi) = wilson(0, 20);
        assert_eq!(p, 0.0);
        assert!(lo == 0.0 && (hi - 0.161).abs() < 1e-3, "{hi}");
        let (_, lo, hi) = wilson(50, 100);
        assert!((lo - 0.404).abs() < 1e-3 && (hi - 0.596).abs() < 1e-3);
    }

    #[test]
    fn every_factor_has_a_name_that_parses_back() {
        for f in Factor::ALL {
            assert_eq!(Factor::parse(f.name()), Some(f));
        }
        assert_eq!(Factor::parse("nope"), None);
    }
}
