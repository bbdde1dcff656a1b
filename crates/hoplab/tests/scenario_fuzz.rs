//! Fuzzing of the scenario parser (issue "Reliability"): mutated copies of every committed
//! `scenarios/*.toml`, structured (lines dropped, duplicated, swapped; values replaced by -1, 0,
//! nan, inf, huge numbers, strings, tables) and byte-level (truncated, bytes flipped, inserted,
//! deleted), never panic; every refusal names its line. The default run is short (CI);
//! `PROPTEST_CASES=100000 cargo test --release --test scenario_fuzz -- --ignored` is the long one.

use hoplab::scenario::Scenario;
use hoplab::study::plan;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

fn files() -> Vec<(String, String)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios");
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    v.sort();
    assert!(v.len() >= 20, "{} scenario files", v.len());
    v
}

const VALUES: [&str; 18] = [
    "-1",
    "0",
    "-0.0",
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "5e-324",
    "1e-308",
    "1e-300",
    "1e300",
    "\"abc\"",
    "\"\"",
    "true",
    "[]",
    "{}",
    "18446744073709551616",
];

/// A structured mutation of `text`: `op` picks what, `a`, `b` where, `v` the value.
fn mutate(text: &str, op: u8, a: usize, b: usize, v: usize) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    if lines.is_empty() {
        return String::new();
    }
    let i = a % lines.len();
    let j = b % lines.len();
    match op % 6 {
        0 => {
            lines.remove(i);
        }
        1 => {
            let l = lines[i].clone();
            lines.insert(j, l);
        }
        2 => lines.swap(i, j),
        3 | 4 => {
            // Replace the value of the first key line at or after i.
            if let Some(k) = (0..lines.len()).map(|d| (i + d) % lines.len()).find(|&k| lines[k].contains('=')) {
                let key = lines[k].split('=').next().unwrap_or("").to_string();
                lines[k] = format!("{key}= {}", VALUES[v % VALUES.len()]);
            }
        }
        _ => {
            // Replace one number literal anywhere on line i.
            let l = &lines[i];
            if let Some(start) = l.find(|c: char| c.is_ascii_digit()) {
                let end =
                    l[start..].find(|c: char| !(c.is_ascii_alphanumeric() || c == '.')).map_or(l.len(), |e| start + e);
                lines[i] = format!("{}{}{}", &l[..start], VALUES[v % VALUES.len()], &l[end..]);
            }
        }
    }
    lines.join("\n") + "\n"
}

/// A byte-level mutation: truncation, flips, insertions, deletions.
fn mutate_bytes(text: &str, ops: &[(u8, usize, u8)]) -> String {
    let mut b = text.as_bytes().to_vec();
    for &(op, at, byte) in ops {
        if b.is_empty() {
            break;
        }
        let i = at % b.len();
        match op % 4 {
            0 => b.truncate(i),
            1 => b[i] ^= byte | 1,
            2 => b.insert(i, byte),
            _ => {
                b.remove(i);
            }
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Parsing (and with it the plan) never panics; a refusal names the line it is about; an
/// accepted file's plan is within the documented limits (issue 33: every run is bounded before
/// it starts).
fn check(name: &str, text: &str) -> Result<(), TestCaseError> {
    let outcome = std::panic::catch_unwind(|| {
        let s = Scenario::parse(text).map_err(|e| e.to_string())?;
        s.plan().map_err(|e| format!("line 0: parsed but its plan failed: {e}"))
    });
    let Ok(result) = outcome else {
        return Err(TestCaseError::fail(format!("{name}: parse panicked on:\n{text}")));
    };
    if let Ok(p) = &result {
        prop_assert!(
            p.work <= plan::MAX_WORK && p.memory <= plan::MAX_MEMORY && p.samples <= plan::MAX_SAMPLES,
            "{name}: a plan past its limits: {p:?}\n---\n{text}"
        );
    }
    if let Err(msg) = result {
        prop_assert!(
            !msg.starts_with("line 0:") && (msg.contains("line ") || msg.starts_with("not in the file")),
            "{name}: refusal without a line: {msg}\n---\n{text}"
        );
    }
    Ok(())
}

fn structured(runner: &mut TestRunner, files: &[(String, String)]) {
    let strategy = (0..files.len(), any::<u8>(), any::<usize>(), any::<usize>(), any::<usize>(), 1usize..4);
    runner
        .run(&strategy, |(f, op, a, b, v, times)| {
            let (name, text) = &files[f];
            let mut t = text.clone();
            for k in 0..times {
                t = mutate(&t, op.wrapping_add(k as u8 * 7), a.wrapping_add(k * 13), b.wrapping_mul(k + 1), v + k);
            }
            check(name, &t)
        })
        .unwrap();
}

fn bytes(runner: &mut TestRunner, files: &[(String, String)]) {
    let strategy = (0..files.len(), prop::collection::vec((any::<u8>(), any::<usize>(), any::<u8>()), 1..6));
    runner
        .run(&strategy, |(f, ops)| {
            let (name, text) = &files[f];
            check(name, &mutate_bytes(text, &ops))
        })
        .unwrap();
}

fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

#[test]
fn mutated_scenarios_never_panic_and_refusals_name_their_line() {
    let files = files();
    structured(&mut TestRunner::new(Config { cases: 2000, ..Config::default() }), &files);
    bytes(&mut TestRunner::new(Config { cases: 2000, ..Config::default() }), &files);
}

/// Every committed file, each value in turn replaced by each hostile value: exhaustive over
/// the files' key lines.
#[test]
fn every_value_of_every_scenario_replaced_by_hostile_values_is_parsed_or_refused_with_its_line() {
    let mut n = 0;
    for (name, text) in files() {
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            if !l.contains('=') || l.trim_start().starts_with('#') {
                continue;
            }
            for v in 0..VALUES.len() {
                check(&name, &mutate(&text, 3, i, 0, v)).unwrap();
                n += 1;
            }
        }
    }
    assert!(n > 1000, "{n} cases");
}

/// The long run (set PROPTEST_CASES, e.g. 100000, for each of the two mutators).
#[test]
#[ignore]
fn scenario_fuzz_long_run() {
    let files = files();
    let n = cases(100_000);
    structured(&mut TestRunner::new(Config { cases: n, ..Config::default() }), &files);
    bytes(&mut TestRunner::new(Config { cases: n, ..Config::default() }), &files);
    eprintln!("{} mutated scenarios parsed", 2 * n);
}
