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

#[path = "common/corpus.rs"]
mod corpus;

use corpus::{spec, strategy};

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
    let result = runner.run(&strategy(), |case| {
        let src = spec(&case);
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
