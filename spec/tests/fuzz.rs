//! Property test: mutated specs (lines deleted, duplicated, moved or swapped; values swapped;
//! numbers and strings replaced by hostile ones; bytes edited; truncation) never panic, and
//! always give either a spec or errors, with every span inside the source.

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering};
use wbc_spec::{parse_str, Diagnostics, SourceMap, Span};

const SEEDS: &[&str] = &[
    include_str!("good/talos_double_support.toml"),
    include_str!("good/talos_four_forces.toml"),
    include_str!("good/talos_thermal.toml"),
    include_str!("good/g1_single_support.toml"),
    include_str!("bad/many_errors_one_run.toml"),
    include_str!("bad/bad_masks.toml"),
    include_str!("bad/thermal_duplicate_pattern.toml"),
];

const NUMBERS: &[&str] = &[
    "-1",
    "-0.0",
    "0",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "1e309",
    "-1e-300",
    "99999999999999999999",
    "0x10",
    "1.5",
    "4294967296",
    "\"0.3\"",
    "true",
    "[]",
    "[1, 2]",
    "[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]",
    "{}",
    "{ a = 1 }",
    "1979-05-27",
    "[[0.1, 0.0, 0.0]]",
    "\"\"",
];

const STRINGS: &[&str] = &[
    "",
    "com",
    "posture",
    "torso",
    "left_sole_link",
    "right_sole_link",
    "a b",
    "*",
    "?",
    "é",
    "thermal.minimax",
    "thermal.weighted",
    "com + / posture",
    "0*com",
    "com / com",
    "posture*2",
    "com + 1e999*torso",
    "xyzrpy",
    "zyx",
    "rpy",
    "",
    "point",
    "four_forces",
    "exact",
    "nullspace",
    "clarabel",
    "neutral",
    "initial",
    "com\\u00e9 / posture",
    "\\\"",
    "com\\t+torso",
];

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(usize),
    DuplicateLine(usize),
    CopyLine(usize, usize),
    SwapLines(usize, usize),
    SwapValues(usize, usize),
    ReplaceNumber(usize, usize),
    ReplaceString(usize, usize),
    ReplaceByte(usize, u8),
    InsertByte(usize, u8),
    DeleteRange(usize, usize),
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let byte = prop_oneof![
        Just(b'"'),
        Just(b'\''),
        Just(b'['),
        Just(b']'),
        Just(b'='),
        Just(b'\n'),
        Just(b'-'),
        Just(b'.'),
        Just(b'#'),
        Just(b'{'),
        32u8..127,
    ];
    prop_oneof![
        any::<usize>().prop_map(Mutation::DeleteLine),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::CopyLine(a, b)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapValues(a, b)),
        (any::<usize>(), 0..NUMBERS.len()).prop_map(|(a, b)| Mutation::ReplaceNumber(a, b)),
        (any::<usize>(), 0..STRINGS.len()).prop_map(|(a, b)| Mutation::ReplaceString(a, b)),
        (any::<usize>(), byte.clone()).prop_map(|(a, b)| Mutation::ReplaceByte(a, b)),
        (any::<usize>(), byte).prop_map(|(a, b)| Mutation::InsertByte(a, b)),
        (any::<usize>(), 1usize..40).prop_map(|(a, b)| Mutation::DeleteRange(a, b)),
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

/// Byte ranges of number-like tokens in value position.
fn number_tokens(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let prev_ok = i == 0 || matches!(b[i - 1], b' ' | b'[' | b',' | b'=');
        if starts && prev_ok {
            let st = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric() || matches!(b[i], b'.' | b'_' | b'+' | b'-'))
            {
                i += 1;
            }
            out.push((st, i));
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of the contents of `"…"` strings on single lines.
fn string_tokens(s: &str) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut off = 0;
    for line in s.split_inclusive('\n') {
        let idx: Vec<usize> = line.match_indices('"').map(|(i, _)| i).collect();
        for pair in idx.chunks(2) {
            if let [a, b] = pair {
                out.push((off + a + 1, off + b));
            }
        }
        off += line.len();
    }
    out
}

fn apply(src: &str, m: &Mutation) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    let n = lines.len().max(1);
    let joined = |lines: Vec<String>| lines.join("\n") + "\n";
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
        Mutation::CopyLine(a, b) if !lines.is_empty() => {
            let l = lines[a % n].clone();
            lines.insert(b % (n + 1), l);
            joined(lines)
        }
        Mutation::SwapLines(a, b) if !lines.is_empty() => {
            lines.swap(a % n, b % n);
            joined(lines)
        }
        Mutation::SwapValues(a, b) => {
            let kv: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].contains(" = "))
                .collect();
            if kv.len() < 2 {
                return src.to_string();
            }
            let (i, j) = (kv[a % kv.len()], kv[b % kv.len()]);
            let split = |l: &str| {
                let p = l.find(" = ").unwrap();
                (l[..p].to_string(), l[p + 3..].to_string())
            };
            let (ki, vi) = split(&lines[i]);
            let (kj, vj) = split(&lines[j]);
            lines[i] = format!("{ki} = {vj}");
            lines[j] = format!("{kj} = {vi}");
            joined(lines)
        }
        Mutation::ReplaceNumber(k, r) => {
            let toks = number_tokens(src);
            if toks.is_empty() {
                return src.to_string();
            }
            let (a, b) = toks[k % toks.len()];
            format!("{}{}{}", &src[..a], NUMBERS[r], &src[b..])
        }
        Mutation::ReplaceString(k, r) => {
            let toks = string_tokens(src);
            if toks.is_empty() {
                return src.to_string();
            }
            let (a, b) = toks[k % toks.len()];
            format!("{}{}{}", &src[..a], STRINGS[r], &src[b..])
        }
        Mutation::ReplaceByte(i, c) => {
            let i = floor(src, i % (src.len() + 1));
            let end = src[i..].chars().next().map_or(i, |ch| i + ch.len_utf8());
            format!("{}{}{}", &src[..i], c as char, &src[end..])
        }
        Mutation::InsertByte(i, c) => {
            let i = floor(src, i % (src.len() + 1));
            format!("{}{}{}", &src[..i], c as char, &src[i..])
        }
        Mutation::DeleteRange(i, len) => {
            let a = floor(src, i % (src.len() + 1));
            let b = floor(src, a + len);
            format!("{}{}", &src[..a], &src[b..])
        }
        Mutation::Truncate(i) => src[..floor(src, i % (src.len() + 1))].to_string(),
        _ => src.to_string(),
    }
}

fn span_ok(src: &str, s: &Span) -> bool {
    s.start <= s.end
        && s.end <= src.len()
        && src.is_char_boundary(s.start)
        && src.is_char_boundary(s.end)
}

fn check_diags(src: &str, d: &Diagnostics, sources: &SourceMap) -> Result<(), TestCaseError> {
    for diag in d {
        let spans = diag
            .span
            .iter()
            .chain(diag.notes.iter().filter_map(|n| n.span.as_ref()));
        for s in spans {
            prop_assert!(
                span_ok(src, s),
                "span {s:?} outside source of {} bytes: {diag:?}",
                src.len()
            );
        }
        prop_assert!(!diag.code.is_empty() && !diag.message.is_empty());
    }
    let human = d.render(sources);
    prop_assert_eq!(human.is_empty(), d.is_empty());
    let json: serde_json::Value = serde_json::from_str(&d.render_json(sources)).unwrap();
    prop_assert_eq!(json.as_array().unwrap().len(), d.len());
    Ok(())
}

/// Checks one source; returns whether it was accepted.
fn run_case(src: &str) -> Result<bool, TestCaseError> {
    let mut sources = SourceMap::new();
    match parse_str(src, "fuzz.toml", &mut sources) {
        Ok((spec, warnings)) => {
            prop_assert!(!warnings.has_errors());
            check_diags(src, &warnings, &sources)?;
            // The resolved model is consistent.
            let mut used = vec![0; spec.tasks.len()];
            for l in &spec.levels {
                prop_assert!(span_ok(src, &l.span));
                for &(i, w) in &l.tasks {
                    prop_assert!(i < spec.tasks.len());
                    prop_assert!(w.is_finite() && w > 0.0);
                    used[i] += 1;
                }
            }
            prop_assert!(used.iter().all(|&u| u <= 1));
            for t in &spec.tasks {
                prop_assert!(span_ok(src, &t.name.span) && span_ok(src, &t.span));
                prop_assert!(t
                    .kp
                    .values()
                    .iter()
                    .chain(t.kd.values())
                    .all(|x| x.is_finite() && *x >= 0.0));
            }
            for c in &spec.contacts {
                prop_assert!(span_ok(src, &c.frame.span));
                prop_assert!(c.mu.value > 0.0 && c.fmin.value >= 0.0);
                prop_assert!(c.fmax.as_ref().is_none_or(|f| f.value >= c.fmin.value));
            }
            prop_assert!(spec.controller.dt.value > 0.0);
            Ok(true)
        }
        Err(errors) => {
            prop_assert!(errors.has_errors());
            check_diags(src, &errors, &sources)?;
            Ok(false)
        }
    }
}

#[test]
fn mutated_specs_never_panic_and_spans_stay_inside() {
    // `WBC_FUZZ_CASES=200000` runs a deeper search; 10 000 is the default.
    let cases = std::env::var("WBC_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(10_000);
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    let (ok, err) = (AtomicUsize::new(0), AtomicUsize::new(0));
    let mut runner = TestRunner::new(config);
    let strategy = (0..SEEDS.len(), prop::collection::vec(mutation(), 1..4));
    let result = runner.run(&strategy, |(seed, muts)| {
        let mut src = SEEDS[seed].to_string();
        for m in &muts {
            src = apply(&src, m);
        }
        let counter = if run_case(&src)? { &ok } else { &err };
        counter.fetch_add(1, Ordering::Relaxed);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    let (ok, err) = (ok.into_inner(), err.into_inner());
    eprintln!("fuzz: {ok} accepted, {err} rejected");
    assert_eq!(ok + err, cases as usize);
    assert!(
        ok > 100 && err > 1000,
        "mutations are not diverse: {ok} ok, {err} errors"
    );
}

#[test]
fn hostile_inputs() {
    for src in [
        "",
        "\n",
        "=",
        "[",
        "[[",
        "[[task]",
        "stack = \"",
        "stack = '''\ncom\n'''",
        "a = [[[[[[[[[[1]]]]]]]]]]",
        "\u{feff}[robot]\nurdf = \"x\"",
        "[robot]\r\nurdf = \"x\"\r\n",
        "[robot]\nurdf = \"é\"\n[[task]]\nname = \"é\"\n",
        "task = 1\ncontact = \"x\"\nrobot = []\nthermal = 3\nlimits = true\ncontroller = 1.0",
        "[[task]]\n[[task]]\n[[task]]\n",
        "stack = \"\\u00e9 / \u{e9}\"\n[robot]\nurdf = \"x\"\n",
    ] {
        run_case(src).map_err(|e| format!("{src:?}: {e}")).unwrap();
    }
}
