//! `wbc::check`, the full check `wbc-compile` runs: every example passes the dry first tick,
//! and every `tests/dry_tick/NAME.toml` (a spec the compiler accepts but that cannot run, on
//! TALOS and G1) gives exactly the diagnostics of `NAME.expected`. `UPDATE_GOLDEN=1` rewrites
//! them. Line 2 of each spec, `# expect: E1xx`, lists codes that must appear. The exact rest
//! checks of the compiler (E120–E122) have their goldens with the compiler's
//! (`compiler/tests/bad/rest_*`). The compiler's mutated-spec corpus goes through the whole check
//! too: 2,000 seeded specs here, 100,000 with
//! `cargo test -p wbc --test dry_tick -- --ignored --nocapture` (counts of every outcome).

use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::fs;
use std::path::PathBuf;
use wbc::check::{check_file, check_source};
use wbc_compiler::UrdfCache;
use wbc_spec::SourceMap;

#[path = "../compiler/tests/common/corpus.rs"]
mod corpus;

fn tomls(dir: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_example_passes_the_dry_tick() {
    let all = tomls("examples");
    assert!(all.len() >= 10);
    for path in all {
        let mut sources = SourceMap::new();
        match check_file(&path, &mut sources) {
            Ok((_, d)) => assert!(d.is_empty(), "{}: {}", path.display(), d.render(&sources)),
            Err(d) => panic!("{}: {}", path.display(), d.render(&sources)),
        }
    }
}

#[test]
fn specs_that_cannot_run_match_golden_diagnostics() {
    let update = std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1");
    let specs = tomls("tests/dry_tick");
    assert!(specs.len() >= 4, "only {} specs", specs.len());
    let mut failures = Vec::new();
    for path in &specs {
        let name = path.display();
        let text = fs::read_to_string(path).unwrap();
        let want: Vec<String> = text
            .lines()
            .find_map(|l| l.strip_prefix("# expect:"))
            .map(|s| s.split(',').map(|c| c.trim().to_string()).collect())
            .unwrap_or_default();
        // The compiler alone accepts it: only the dry tick finds the problem.
        let mut sources = SourceMap::new();
        if let Err(d) = wbc_compiler::compile_file(path, &mut sources) {
            failures.push(format!(
                "{name}: the compiler refuses it: {}",
                d.render(&sources)
            ));
        }
        let mut sources = SourceMap::new();
        let diags = match check_file(path, &mut sources) {
            Ok((_, d)) => {
                failures.push(format!("{name}: passes the check"));
                d
            }
            Err(d) => d,
        };
        let codes: Vec<&str> = diags.iter().map(|d| d.code.as_str()).collect();
        if want.is_empty() {
            failures.push(format!("{name}: no `# expect:` line"));
        }
        for c in &want {
            if !codes.contains(&c.as_str()) {
                failures.push(format!("{name}: expected code {c}, got {codes:?}"));
            }
        }
        let out = diags.render(&sources);
        let golden = path.with_extension("expected");
        if update {
            fs::write(&golden, &out).unwrap();
            continue;
        }
        match fs::read_to_string(&golden) {
            Ok(g) if g == out => {}
            Ok(g) => failures.push(format!(
                "{name}: diagnostics differ from {}\n--- expected\n{g}\n--- actual\n{out}",
                golden.display()
            )),
            Err(_) => failures.push(format!("{name}: missing {}", golden.display())),
        }
    }
    // Each kind on both robots.
    for kind in ["stand_torque", "tick_infeasible"] {
        for robot in ["talos", "g1"] {
            let p = PathBuf::from(format!("tests/dry_tick/{kind}_{robot}.toml"));
            if !specs.contains(&p) {
                failures.push(format!("no {}", p.display()));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// `cases` specs of the compiler's fuzz corpus (seeded) through compile + dry tick: no panic, and
/// the count of every outcome (accepted, or the code of the first error).
fn corpus_run(cases: u32) -> BTreeMap<String, usize> {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let cache = RefCell::new(UrdfCache::new());
    let out = RefCell::new(BTreeMap::new());
    let show = std::env::var("WBC_FUZZ_SHOW").ok();
    let shown = RefCell::new(0);
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[7; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let result = runner.run(&corpus::strategy(), |case| {
        let src = corpus::spec(&case);
        let mut sources = SourceMap::new();
        let r = check_source(
            &src,
            "examples/fuzz.toml",
            &mut sources,
            &mut cache.borrow_mut(),
        );
        let key = match r {
            Ok((_, d)) => {
                proptest::prop_assert!(!d.has_errors());
                "accepted".to_string()
            }
            Err(d) => {
                let text = d.render(&sources);
                let code = d
                    .iter()
                    .find(|x| x.is_error())
                    .map_or("error without code".into(), |x| x.code.clone());
                // `WBC_FUZZ_SHOW=E123` prints the diagnostics of the first few such specs.
                if show.as_deref() == Some(code.as_str()) && *shown.borrow() < 12 {
                    *shown.borrow_mut() += 1;
                    eprintln!("{text}");
                }
                code
            }
        };
        *out.borrow_mut().entry(key).or_insert(0) += 1;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    out.into_inner()
}

fn print(counts: &BTreeMap<String, usize>, secs: f64) {
    let total: usize = counts.values().sum();
    eprintln!("check fuzz: {total} specs through compile + dry tick in {secs:.1} s");
    for (k, n) in counts {
        eprintln!("  {k}: {n}");
    }
}

#[test]
fn mutated_specs_check_without_panic() {
    let start = std::time::Instant::now();
    let counts = corpus_run(2_000);
    print(&counts, start.elapsed().as_secs_f64());
    assert!(
        counts.get("accepted").copied().unwrap_or(0) > 100,
        "{counts:?}"
    );
}

/// The long run (not in CI): 100,000 mutated specs through compile + dry tick.
#[test]
#[ignore]
fn hundred_thousand_mutated_specs_check() {
    let start = std::time::Instant::now();
    let counts = corpus_run(100_000);
    print(&counts, start.elapsed().as_secs_f64());
    assert_eq!(counts.values().sum::<usize>(), 100_000);
}
