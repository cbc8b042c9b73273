//! Property test through the whole compile path (spec → URDF → Program → `Controller::new`):
//! mutated example specs never panic, always give a program or errors, and every program the
//! compiler accepts is one the runtime instantiates. The URDFs are read once (cached).
//!
//! CI runs 10,000 cases (`WBC_FUZZ_CASES` overrides); the 100,000-case run with the count of
//! every outcome is `cargo test -p wbc-compiler --test fuzz -- --ignored --nocapture`.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::ops::Range;
use wbc_compiler::{compile_source, UrdfCache};
use wbc_runtime::controller::Controller;
use wbc_spec::SourceMap;

const SEEDS: &[&str] = &[
    include_str!("../../examples/talos_balance.toml"),
    include_str!("../../examples/talos_four_forces.toml"),
    include_str!("../../examples/talos_exact_cone.toml"),
    include_str!("../../examples/talos_walking.toml"),
    include_str!("../../examples/talos_hand_support.toml"),
    include_str!("../../examples/talos_thermal.toml"),
    include_str!("../../examples/g1_balance.toml"),
    include_str!("../../examples/g1_four_forces.toml"),
    include_str!("../../examples/talos_squat_pads.toml"),
];

/// Replacement values aimed at the names the compiler resolves and the sizes it lays out.
const WORDS: &[&str] = &[
    "left_sole_link",
    "right_sole_link",
    "left_sole_lnk",
    "torso_2_link",
    "base_link",
    "gripper_right_base_link",
    "leg_left_6_link",
    "left_ankle_roll_link",
    "*",
    "leg_*",
    "leg_*_9_joint",
    "arm_*",
    "head_*",
    "*_knee_joint",
    "",
    "exact",
    "pyramid",
    "point",
    "four_forces",
    "wrench_cone",
    "dense",
    "clarabel",
    "frame",
    "posture",
    "orientation",
    "angular_momentum",
    "rpy",
    "x",
    "neutral",
    "initial",
    "com / posture / torso",
    "posture / com",
    "../nowhere.urdf",
    "talos_balance.toml",
];

const LINES: &[&str] = &[
    "floating_base = false",
    "controlled_joints = [\"leg_*\", \"torso_*\"]",
    "controlled_joints = \"arm_*\"",
    "between = [\"leg_right_3_link\", \"leg_right_4_link\"]",
    "between = [\"leg_left_6_link\", \"left_sole_link\"]",
    "cone = \"exact\"",
    "solver.backend = \"dense\"",
    "normal = [0.0, 0.6, 0.8]",
    "corners = [[0.1, 0.05, 0.0], [-0.1, 0.05, 0.0], [-0.1, -0.05, 0.0], [0.1, -0.06, 0.0]]",
    "corners = [[0.1, 0.05, 0.0], [-0.1, 0.05, 0.01], [-0.1, -0.05, 0.0]]",
    "torque = { \"leg_*\" = 10.0, \"nope\" = 1.0 }",
    "joints = [\"leg_left_*\"]",
    "reference.position = [0.0, 0.0, 1.0]",
    "reference.rpy = [0.1, 0.2, 0.3]",
    "mask = \"xz\"",
    "active = false",
    "model = \"point\"",
    "[[task]]\nname = \"extra\"\nkind = \"frame\"\nframe = \"torso_2_link\"\nkp = 1.0",
    "[[contact]]\nname = \"hand\"\nframe = \"gripper_left_base_link\"\nmodel = \"point\"\nmu = 0.4",
    "[limits]\nposition = false\nvelocity = false",
    "[controller]\nformulation = \"nullspace\"",
    "formulation = \"nullspace\"",
];

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    ReplaceString(usize, usize),
    ReplaceNumber(usize, usize),
    InsertLine(usize, usize),
    ReplaceByte(usize, u8),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (any::<usize>(), 0..WORDS.len()).prop_map(|(a, b)| Mutation::ReplaceString(a, b)),
        (any::<usize>(), 0..6usize).prop_map(|(a, b)| Mutation::ReplaceNumber(a, b)),
        (any::<usize>(), 0..LINES.len()).prop_map(|(a, b)| Mutation::InsertLine(a, b)),
        (any::<usize>(), 32u8..127).prop_map(|(a, b)| Mutation::ReplaceByte(a, b)),
        any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn floor(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(src: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    let joined = |l: Vec<String>| l.join("\n") + "\n";
    match *m {
        Mutation::DeleteLine(i) if !lines.is_empty() => {
            lines.remove(i % n);
            joined(lines)
        }
        Mutation::DuplicateLine(i) if !lines.is_empty() => {
            let l = lines[i % n].clone();
            lines.insert(i % n, l);
            joined(lines)
        }
        Mutation::SwapLines(a, b) if !lines.is_empty() => {
            lines.swap(a % n, b % n);
            joined(lines)
        }
        Mutation::InsertLine(a, k) => {
            lines.insert(a % (lines.len() + 1), LINES[k].to_string());
            joined(lines)
        }
        Mutation::ReplaceString(k, w) => {
            let quotes: Vec<usize> = src.match_indices('"').map(|(i, _)| i).collect();
            let pairs: Vec<(usize, usize)> = quotes
                .chunks(2)
                .filter(|c| c.len() == 2)
                .map(|c| (c[0] + 1, c[1]))
                .filter(|(a, b)| !src[*a..*b].contains('\n'))
                .collect();
            if pairs.is_empty() {
                return src.to_string();
            }
            let (a, b) = pairs[k % pairs.len()];
            format!("{}{}{}", &src[..a], WORDS[w], &src[b..])
        }
        Mutation::ReplaceNumber(k, v) => {
            let nums: Vec<(usize, usize)> = src
                .match_indices(|c: char| c.is_ascii_digit())
                .map(|(i, _)| i)
                .filter(|&i| i == 0 || !src.as_bytes()[i - 1].is_ascii_alphanumeric())
                .map(|i| {
                    let e = src[i..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(src.len(), |e| i + e);
                    (i, e)
                })
                .collect();
            if nums.is_empty() {
                return src.to_string();
            }
            let (a, b) = nums[k % nums.len()];
            let val = ["0", "0.0001", "1e6", "3", "100", "0.5"][v];
            format!("{}{}{}", &src[..a], val, &src[b..])
        }
        Mutation::ReplaceByte(i, c) => {
            let i = floor(src, i % (src.len() + 1));
            let end = src[i..].chars().next().map_or(i, |ch| i + ch.len_utf8());
            format!("{}{}{}", &src[..i], c as char, &src[end..])
        }
        Mutation::Truncate(i) => src[..floor(src, i % (src.len() + 1))].to_string(),
        _ => src.to_string(),
    }
}

/// Outcomes of a fuzz run: programs compiled, and failures by the code of their first error.
#[derive(Default)]
struct Outcomes {
    compiled: usize,
    spec_errors: usize,
    compiler_errors: usize,
    first_error: BTreeMap<String, usize>,
}

/// Runs `cases` mutated specs (seeded: the same corpus every run) through the compiler and, where
/// it accepts, `Controller::new`.
fn run(cases: u32) -> Outcomes {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let cache = RefCell::new(UrdfCache::new());
    let out = RefCell::new(Outcomes::default());
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let strategy = (0..SEEDS.len(), prop::collection::vec(mutation(), 1..4));
    let result = runner.run(&strategy, |(seed, muts)| {
        let mut src = SEEDS[seed].to_string();
        for m in &muts {
            src = apply(&src, m);
        }
        let mut sources = SourceMap::new();
        let r = compile_source(
            &src,
            "../examples/fuzz.toml",
            &mut sources,
            &mut cache.borrow_mut(),
        );
        match r {
            Ok((p, warnings)) => {
                prop_assert!(!warnings.has_errors());
                let l = &p.layout;
                let cols: usize = l.variables.iter().map(|v| v.cols.len()).sum();
                prop_assert_eq!(cols, l.n);
                for b in l.constraints.iter().chain(l.levels.iter().flatten()) {
                    let c: usize = b.cols.iter().map(Range::len).sum();
                    prop_assert!(b.cols.iter().all(|r| r.end <= l.n));
                    prop_assert!(
                        b.nnz <= b.rows * c,
                        "{}: nnz {} > {}×{}",
                        b.name,
                        b.nnz,
                        b.rows,
                        c
                    );
                }
                for c in &p.contacts {
                    prop_assert!(c.frame < p.model.frames.len());
                }
                for t in &p.tasks {
                    prop_assert_eq!(t.mask.len(), t.dim());
                    prop_assert_eq!(t.weight.len(), t.dim());
                }
                // The program contract: the runtime instantiates what the compiler accepts.
                if let Err(e) = Controller::new(&p) {
                    prop_assert!(
                        false,
                        "Controller::new refuses a compiled program: {e}\n{src}"
                    );
                }
                out.borrow_mut().compiled += 1;
            }
            Err(d) => {
                prop_assert!(d.has_errors());
                let first = d.iter().find(|x| x.is_error()).map(|x| x.code.clone());
                let mut o = out.borrow_mut();
                match &first {
                    Some(c) if c.starts_with("E1") => o.compiler_errors += 1,
                    _ => o.spec_errors += 1,
                }
                *o.first_error.entry(first.unwrap_or_default()).or_default() += 1;
                let _ = d.render(&sources);
            }
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    out.into_inner()
}

fn report(o: &Outcomes, cases: u32, secs: f64) {
    eprintln!(
        "compile fuzz: {cases} specs in {secs:.1} s: {} compiled (Controller::new ok for each), {} spec errors, {} URDF-level errors",
        o.compiled, o.spec_errors, o.compiler_errors
    );
    for (code, n) in &o.first_error {
        eprintln!("  first error {code}: {n}");
    }
}

#[test]
fn mutated_specs_compile_or_fail_cleanly() {
    let cases = std::env::var("WBC_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let start = std::time::Instant::now();
    let o = run(cases);
    report(&o, cases, start.elapsed().as_secs_f64());
    let (ok, spec, urdf) = (o.compiled, o.spec_errors, o.compiler_errors);
    assert_eq!(ok + spec + urdf, cases as usize);
    if cases >= 10_000 {
        assert!(
            ok > 500 && spec > 500 && urdf > 200,
            "not diverse: {ok} / {spec} / {urdf}"
        );
    }
}

/// The long run (not in CI): 100,000 mutated specs, no panic, every accepted program
/// instantiated; prints the count of each outcome.
#[test]
#[ignore]
fn hundred_thousand_mutated_specs() {
    let cases = 100_000;
    let start = std::time::Instant::now();
    let o = run(cases);
    report(&o, cases, start.elapsed().as_secs_f64());
    assert_eq!(
        o.compiled + o.spec_errors + o.compiler_errors,
        cases as usize
    );
}
