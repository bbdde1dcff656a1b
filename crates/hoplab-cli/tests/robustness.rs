//! The robustness commands end to end: `hoplab viability` on vibly's set-up gives vibly's counts
//! and survives an interruption byte for byte (any thread count); `hoplab mfpt` agrees with its
//! Monte Carlo; `hoplab basins` and the scenario kinds; bad input names the flag and exits 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn hoplab(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hoplab"));
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run hoplab")
}

fn ok(args: &[&str]) -> String {
    let out = hoplab(args, &[]);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hoplab-robustness-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).expect("json")
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// vibly's fixture holds 23,909 failed pairs, 5,066 viable ones and 170 viable states of 180.
#[test]
fn viability_default_is_vibly_set_up_and_resumes_to_the_same_bytes() {
    let one = tmp("v-one");
    let s = json(&ok(&["viability", "--out", one.to_str().unwrap(), "--threads", "1", "--json"]));
    let sum = &s["summary"];
    assert_eq!((sum["pairs"].as_u64(), sum["states"].as_u64()), (Some(28_980), Some(180)));
    let share = |k: &str| sum[k].as_f64().unwrap();
    assert!((share("failed_share") * 28_980.0 - 23_909.0).abs() < 1e-6);
    assert!((share("viable_share") * 28_980.0 - 5_066.0).abs() < 1e-6);
    assert!((share("kernel_share") * 180.0 - 170.0).abs() < 1e-6);
    // Interrupted after 3 chunks, resumed on two threads: the same files.
    let cut = tmp("v-cut");
    let c = cut.to_str().unwrap();
    let first = hoplab(&["viability", "--out", c, "--threads", "2"], &[("HOPLAB_STOP_AFTER_CHUNKS", "3")]);
    assert!(first.status.success());
    assert!(!cut.join("states.csv").exists(), "an interrupted run writes no tables");
    ok(&["viability", "--out", c, "--threads", "2", "--resume"]);
    for f in ["states.csv", "pairs.csv"] {
        assert_eq!(read(&one.join(f)), read(&cut.join(f)), "{f}");
    }
    // The same study as a scenario file.
    let scen = tmp("v-scenario");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/robustness-viability-slip.toml");
    let s = json(&ok(&["run", path, "--out", scen.to_str().unwrap(), "--json"]));
    assert!((s["summary"]["viable_share"].as_f64().unwrap() * 28_980.0 - 5_066.0).abs() < 1e-6);
    for d in [one, cut, scen] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn mfpt_agrees_with_its_monte_carlo() {
    let out = tmp("mfpt");
    let s = json(&ok(&[
        "mfpt",
        "--sigmas",
        "0.06",
        "--policies",
        "fixed,deadbeat",
        "--nodes",
        "300",
        "--cells",
        "100",
        "--episodes",
        "3000",
        "--refine",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]));
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        assert_eq!(r["agrees"], true, "{r}");
        assert!(r["log10_change"].as_f64().unwrap() < 0.1, "{r}");
        let (m, l) = (r["mfpt"].as_f64().unwrap(), r["lambda2"].as_f64().unwrap());
        assert!(m > 5.0 && m < 50.0 && l > 0.8 && l < 1.0, "{r}");
    }
    for f in ["mfpt.csv", "curves.csv", "mfpt.png", "summary.json"] {
        assert!(out.join(f).exists(), "{f}");
    }
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn basins_of_one_gait_and_bad_input() {
    let out = tmp("basins");
    let s = json(&ok(&[
        "basins",
        "--model",
        "td-slip",
        "--z",
        "1.3",
        "--vy",
        "1.5",
        "--states-z",
        "1.2:1.4:5",
        "--states-vy",
        "1.4:1.6:5",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]));
    let share = s["share"].as_f64().unwrap();
    assert!(share > 0.0 && share <= 1.0, "{s}");
    assert!(out.join("basin.csv").exists() && out.join("basin.png").exists());
    let bad = hoplab(&["basins", "--strides", "0", "--out", out.to_str().unwrap()], &[]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("strides"));
    let bad = hoplab(
        &[
            "viability",
            "--model",
            "td-slip",
            "--z",
            "1:2:3",
            "--vy",
            "1:2:3",
            "--theta",
            "0.5,0.4",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("theta"), "{}", String::from_utf8_lossy(&bad.stderr));
    let bad = hoplab(&["mfpt", "--sigmas", "-0.1", "--out", out.to_str().unwrap()], &[]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sigmas"));
    let _ = std::fs::remove_dir_all(out);
}
