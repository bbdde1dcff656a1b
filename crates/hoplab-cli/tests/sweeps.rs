//! Sweeps end to end: an interrupted (killed) sweep resumed gives the same files as an
//! uninterrupted one; three shards merged give the same tables as one run; the thread count does
//! not change a byte; the summaries have the fields the issue names.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn hoplab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoplab")).args(args).output().expect("run hoplab")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hoplab-sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A small sweep: 3 models x 6x6 initial conditions x terrains 1-3, 60 + 60 strides.
fn small(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = ["rough-sweep", "--grid", "6x6", "--steps", "60", "--terrains", "1-3", "--chunk", "2"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    v.push("--out".into());
    v.push(out.display().to_string());
    v.extend(extra.iter().map(|s| s.to_string()));
    v
}

fn run_ok(args: &[String]) -> Output {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = hoplab(&a);
    assert!(out.status.success(), "{:?}: {}", a, String::from_utf8_lossy(&out.stderr));
    out
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn killed_sweep_resumes_to_identical_files() {
    let whole = tmp("whole");
    run_ok(&small(&whole, &["--threads", "2"]));
    // The same sweep, killed once some chunks are on disk, then resumed on one thread.
    let cut = tmp("cut");
    let args = small(&cut, &["--threads", "1"]);
    let mut child = Command::new(env!("CARGO_BIN_EXE_hoplab"))
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let chunks = cut.join("chunks");
    let t0 = Instant::now();
    let count = || {
        std::fs::read_dir(&chunks)
            .map(|d| d.flatten().filter(|e| !e.file_name().to_string_lossy().starts_with('.')).count())
            .unwrap_or(0)
    };
    while count() < 3 && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    let killed_with = count();
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert!(killed_with >= 3, "no chunk written within a minute");
    assert!(killed_with < 54, "the sweep finished before it could be killed: nothing was resumed");
    eprintln!("killed with {killed_with} of 54 chunks on disk (exit {status:?})");
    // A plain rerun is refused: the folder holds a sweep.
    let refused = hoplab(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--resume"));
    let mut resume = args.clone();
    resume.push("--resume".into());
    run_ok(&resume);
    for f in ["rough-sweep.csv", "rough-sweep.parquet", "tables.md", "summary.json"] {
        if f == "tables.md" {
            // Its first lines carry the run's wall time.
            let strip = |b: Vec<u8>| String::from_utf8(b).unwrap().lines().skip(3).collect::<Vec<_>>().join("\n");
            assert_eq!(strip(read(&whole.join(f))), strip(read(&cut.join(f))), "{f}");
        } else {
            assert_eq!(read(&whole.join(f)), read(&cut.join(f)), "{f} differs after resume");
        }
    }
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&cut);
}

/// Runs `args` stopped after `k` chunks by the store's test hook (HOPLAB_STOP_AFTER_CHUNKS), as a
/// kill would leave it; returns the chunks on disk.
fn interrupted(args: &[String], out: &Path, k: usize) -> usize {
    let out_status = Command::new(env!("CARGO_BIN_EXE_hoplab"))
        .args(args)
        .env("HOPLAB_STOP_AFTER_CHUNKS", k.to_string())
        .output()
        .expect("run hoplab");
    assert!(out_status.status.success(), "{}", String::from_utf8_lossy(&out_status.stderr));
    std::fs::read_dir(out.join("chunks"))
        .map(|d| d.flatten().filter(|e| !e.file_name().to_string_lossy().starts_with('.')).count())
        .unwrap_or(0)
}

/// Timing-free interruption (issue "Reliability"): each sweep stopped after exactly 7 chunks, then
/// resumed on 2 threads, gives the same table and summary bytes as an uninterrupted run on 2
/// threads and as one on 1 thread.
#[test]
fn interrupted_sweeps_resume_to_the_bytes_of_uninterrupted_runs_on_any_thread_count() {
    for command in ["rough-sweep", "deadbeat"] {
        let args = |out: &Path, threads: &str| -> Vec<String> {
            let mut v: Vec<String> = [command, "--grid", "5x4", "--steps", "40", "--terrains", "3", "--chunk", "3"]
                .iter()
                .map(|s| s.to_string())
                .collect();
            v.extend(["--out".to_string(), out.display().to_string(), "--threads".into(), threads.into()]);
            v
        };
        let (two, one, cut) =
            (tmp(&format!("{command}-2")), tmp(&format!("{command}-1")), tmp(&format!("{command}-cut")));
        run_ok(&args(&two, "2"));
        run_ok(&args(&one, "1"));
        let present = interrupted(&args(&cut, "2"), &cut, 7);
        assert_eq!(present, 7, "{command}: the hook stops after 7 chunks");
        assert!(!cut.join("summary.json").exists(), "{command}: an interrupted run has no summary");
        let mut resume = args(&cut, "2");
        resume.push("--resume".into());
        run_ok(&resume);
        let table = if command == "deadbeat" { "deadbeat.csv" } else { "rough-sweep.csv" };
        for f in [table, "summary.json"] {
            let whole = read(&two.join(f));
            assert_eq!(whole, read(&one.join(f)), "{command}: {f} differs between 1 and 2 threads");
            assert_eq!(whole, read(&cut.join(f)), "{command}: {f} differs after the interruption");
        }
        for d in [two, one, cut] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}

/// `stability-map --model td-slip` gives the same CSV on 1 and 2 threads.
#[test]
fn td_slip_stability_maps_do_not_depend_on_the_thread_count() {
    let (a, b) = (tmp("map-1"), tmp("map-2"));
    for (out, threads) in [(&a, "1"), (&b, "2")] {
        let o = out.display().to_string();
        run_ok(
            &["stability-map", "--model", "td-slip", "--grid", "6x5", "--threads", threads, "--out", &o]
                .map(String::from),
        );
    }
    assert_eq!(read(&a.join("td-slip.csv")), read(&b.join("td-slip.csv")));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

/// `optimize-gait` over a grid gives the same table on 1 and 2 worker threads (RAYON_NUM_THREADS).
#[test]
fn optimized_gaits_do_not_depend_on_the_thread_count() {
    let (a, b) = (tmp("opt-1"), tmp("opt-2"));
    for (out, threads) in [(&a, "1"), (&b, "2")] {
        let o = out.display().to_string();
        let r = Command::new(env!("CARGO_BIN_EXE_hoplab"))
            .args(["optimize-gait", "--model", "md-slip", "--grid", "5x4", "--out", &o])
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    }
    let table = read(&a.join("md-slip-optimized.csv"));
    assert!(table.split(|&c| c == b'\n').count() > 20, "a table of the 20 cells");
    assert_eq!(table, read(&b.join("md-slip-optimized.csv")));
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

/// `reproduce` resumes its Sect. 5 sweeps: Tables 4-6 stopped after 2 chunks (the entry reports
/// that the sweep did not complete), then run again, give the sweep's table and summary bytes of
/// an uninterrupted reproduction. `--full` runs the same code on the paper's grid.
#[test]
fn an_interrupted_reproduction_resumes_its_sweeps() {
    let (whole, cut) = (tmp("repro-whole"), tmp("repro-cut"));
    let args = |out: &Path| -> Vec<String> {
        ["reproduce", "--only", "paper2-tables4-6", "--out", &out.display().to_string()].map(String::from).to_vec()
    };
    run_ok(&args(&whole));
    let stopped = Command::new(env!("CARGO_BIN_EXE_hoplab"))
        .args(args(&cut))
        .env("HOPLAB_STOP_AFTER_CHUNKS", "2")
        .output()
        .unwrap();
    assert!(!stopped.status.success(), "an entry whose sweep did not complete fails the command");
    assert!(String::from_utf8_lossy(&stopped.stderr).contains("did not complete"));
    let chunks = std::fs::read_dir(cut.join("rough-sweep-quick/chunks")).unwrap().count();
    assert_eq!(chunks, 2, "two chunks kept");
    run_ok(&args(&cut));
    for f in ["rough-sweep.csv", "summary.json"] {
        let p = |d: &Path| d.join("rough-sweep-quick").join(f);
        assert_eq!(read(&p(&whole)), read(&p(&cut)), "{f} differs after the interruption");
    }
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&cut);
}

/// `--ensemble N --seed S`: the same object twice, with mean, std, min, max of every percentage
/// per model and terrain, and the paper's value and whether it lies inside the range.
#[test]
fn terrain_ensembles_are_reproducible_and_summarised() {
    let run = |name: &str| -> serde_json::Value {
        let out = tmp(name);
        let o = out.display().to_string();
        let args = ["rough-sweep", "--models", "md-slip", "--terrains", "3", "--grid", "3x3", "--steps", "40"];
        let a: Vec<&str> =
            args.iter().copied().chain(["--ensemble", "3", "--seed", "7", "--out", &o, "--json"]).collect();
        let v = serde_json::from_slice(&run_ok(&a.iter().map(|s| s.to_string()).collect::<Vec<_>>()).stdout).unwrap();
        assert_eq!(serde_json::from_slice::<serde_json::Value>(&read(&out.join("summary.json"))).unwrap(), v);
        let _ = std::fs::remove_dir_all(&out);
        v
    };
    let (a, b) = (run("ens-a"), run("ens-b"));
    assert_eq!(a, b);
    let e = &a["md-slip"]["3"]["ensemble"];
    for k in ["mean", "std", "min", "max"] {
        assert!(e[k]["fail_pct_robust"].is_number() && e[k]["fail_pct"].is_number(), "{e}");
    }
    assert_eq!(e["members"], 3);
    assert_eq!(e["paper"]["fail_pct"], 37.5);
    assert!(e["paper_inside_range"]["fail_pct"].is_boolean());
    assert!(e["min"]["fail_pct"].as_f64() <= e["max"]["fail_pct"].as_f64());
}

#[test]
fn three_shards_merge_to_the_tables_of_one_run() {
    let one = tmp("one");
    let j: serde_json::Value = serde_json::from_slice(&run_ok(&small(&one, &["--json"])).stdout).unwrap();
    // Summary fields of the issue, for every model and terrain.
    for m in ["slip", "td-slip", "md-slip"] {
        for t in ["1", "2", "3"] {
            for k in ["fail_pct", "fail_after_flat_pct", "returned_pct"] {
                assert!(j[m][t][k].is_number(), "{m} {t} {k}: {}", j[m][t]);
            }
        }
    }
    let sharded = tmp("sharded");
    for i in 0..3 {
        let shard = format!("{i}/3");
        let out = run_ok(&small(&sharded, &["--shard", &shard]));
        // Only the last shard completes the set and merges.
        assert_eq!(
            sharded.join("summary.json").exists(),
            i == 2,
            "after shard {i}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let merged: serde_json::Value =
        serde_json::from_slice(&run_ok(&small(&sharded, &["--resume", "--json"])).stdout).unwrap();
    assert_eq!(merged, j);
    assert_eq!(read(&one.join("rough-sweep.csv")), read(&sharded.join("rough-sweep.csv")));
    // Different parameters in the same folder are refused, naming the folder.
    let mut other = small(&sharded, &["--resume"]);
    other[4] = "61".into();
    let a: Vec<&str> = other.iter().map(String::as_str).collect();
    let out = hoplab(&a);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("different sweep"));
    let _ = std::fs::remove_dir_all(&one);
    let _ = std::fs::remove_dir_all(&sharded);
}

#[test]
fn deadbeat_and_terrain_summaries_have_the_named_fields() {
    let out = tmp("deadbeat");
    let o = out.display().to_string();
    let r = hoplab(&["deadbeat", "--grid", "3x3", "--steps", "20", "--terrains", "2-3", "--out", &o, "--json"]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let j: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    for m in ["slip", "td-slip", "md-slip"] {
        for t in ["2", "3"] {
            for k in ["p_z", "p_ydot", "p_a"] {
                assert!(j[m][t][k]["mean"].is_number() && j[m][t][k]["std"].is_number(), "{m} {t} {k}: {}", j[m][t]);
            }
        }
    }
    // The readings of Table 7 (docs/paper-deviations.md): measured on the same runs, so falls
    // included can only add runs, and the height reading changes P_z and P_a but not P_ydot.
    for m in ["slip", "td-slip", "md-slip"] {
        for t in ["2", "3"] {
            let (e, r) = (&j[m][t], &j[m][t]["readings"]);
            assert_eq!(r["ground"]["p_ydot"], e["p_ydot"], "{m} {t}");
            assert_eq!(r["ground"]["runs"], e["runs"]);
            assert!(r["datum_with_falls"]["runs"].as_u64() >= e["runs"].as_u64());
            assert!(r["ground_with_falls"]["p_a"]["mean"].is_number());
        }
    }
    let table = String::from_utf8_lossy(&read(&out.join("table7.md"))).to_string();
    assert!(table.contains("ground below, falls included") && table.contains("lowest P_a"), "{table}");
    // A deadbeat ensemble keeps each finished member, and --resume reads it back: same object.
    let ens = |extra: &[&str]| -> serde_json::Value {
        let mut a = vec!["deadbeat", "--models", "md-slip", "--grid", "2x2", "--steps", "15", "--terrains", "6"];
        a.extend(["--ensemble", "2", "--seed", "3", "--out", &o, "--json"]);
        a.extend(extra);
        let r = hoplab(&a);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        serde_json::from_slice(&r.stdout).unwrap()
    };
    let _ = std::fs::remove_dir_all(&out);
    let first = ens(&[]);
    assert!(out.join("ensemble/seed-3-member-1.json").exists());
    let e = &first["md-slip"]["6"]["ensemble"];
    for k in ["mean", "std", "min", "max"] {
        assert!(e[k]["p_a_mean"].is_number() && e[k]["p_z_std"].is_number(), "{e}");
    }
    assert_eq!(e["paper"]["p_a_mean"], 0.128);
    assert_eq!(ens(&["--resume"]), first);
    let t = hoplab(&["terrain", "--id", "5", "--json"]);
    assert!(t.status.success());
    let j: serde_json::Value = serde_json::from_slice(&t.stdout).unwrap();
    assert!((j["mean"].as_f64().unwrap() - 0.13136).abs() < 5e-6);
    assert!((j["variance"].as_f64().unwrap() - 0.00911).abs() < 5e-6);
    assert!((j["average_power"].as_f64().unwrap() - 0.02636).abs() < 5e-6);
    assert_eq!(j["period"].as_f64(), Some(10.0));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_sweep_flags_are_named_errors() {
    let out = tmp("bad");
    let o = out.display().to_string();
    for (args, needle) in [
        (vec!["rough-sweep", "--terrains", "0-9", "--out", &o], "--terrains"),
        (vec!["rough-sweep", "--models", "slip,dissipative-slip", "--out", &o], "--models"),
        (vec!["rough-sweep", "--grid", "10", "--out", &o], "--grid"),
        (vec!["rough-sweep", "--steps", "0", "--out", &o], "--steps"),
        (vec!["rough-sweep", "--shard", "3/3", "--out", &o], "--shard"),
        (vec!["rough-sweep", "--rtol", "0", "--out", &o], "--rtol"),
        (vec!["rough-sweep", "--k", "-1", "--out", &o], "k"),
        (vec!["deadbeat", "--c", "nan", "--out", &o], "c"),
        (vec!["deadbeat", "--desired", "1.5", "--out", &o], "desired"),
        (vec!["deadbeat", "--desired=-1,3", "--out", &o], "desired"),
        (vec!["rough-sweep", "--perturb", "0.5", "--out", &o], "--perturb"),
        (vec!["terrain", "--id", "8"], "--id"),
    ] {
        let r = hoplab(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

fn run_with_lanes(args: &[String], lanes: &str, threads: &str) {
    let out = Command::new(env!("CARGO_BIN_EXE_hoplab"))
        .args(args)
        .env("HOPLAB_LANES", lanes)
        .env("RAYON_NUM_THREADS", threads)
        .output()
        .expect("run hoplab");
    assert!(out.status.success(), "{args:?} with HOPLAB_LANES={lanes}: {}", String::from_utf8_lossy(&out.stderr));
}

/// The lane-batched engine (docs/lanes.md) and the forced scalar path write the same bytes, on
/// one thread and on two: rough-sweep's CSV and Parquet (every run's fate, strides and final
/// apex), its summary's numbers, and the deadbeat's rows (the controller's inverse-map strides
/// run in lanes too).
#[test]
fn lane_and_scalar_sweeps_write_the_same_bytes() {
    let no_seconds = |p: &Path| -> String {
        String::from_utf8_lossy(&read(p)).lines().filter(|l| !l.contains("seconds")).collect::<Vec<_>>().join("\n")
    };
    let mut outs = Vec::new();
    for (lanes, threads) in [("scalar", "1"), ("baseline", "2"), ("auto", "1"), ("auto", "2")] {
        let d = tmp(&format!("lanes-{lanes}-{threads}"));
        run_with_lanes(&small(&d.join("rough"), &["--perturb-on", "all"]), lanes, threads);
        let deadbeat: Vec<String> =
            ["deadbeat", "--grid", "4x4", "--steps", "40", "--terrains", "2,3", "--chunk", "3", "--out"]
                .iter()
                .map(|s| s.to_string())
                .chain([d.join("deadbeat").display().to_string()])
                .collect();
        run_with_lanes(&deadbeat, lanes, threads);
        outs.push((
            read(&d.join("rough/rough-sweep.csv")),
            read(&d.join("rough/rough-sweep.parquet")),
            no_seconds(&d.join("rough/summary.json")),
            read(&d.join("deadbeat/deadbeat.csv")),
        ));
        let _ = std::fs::remove_dir_all(&d);
    }
    for (i, o) in outs.iter().enumerate().skip(1) {
        assert!(o.0 == outs[0].0, "rough-sweep.csv differs in run {i}");
        assert!(o.1 == outs[0].1, "rough-sweep.parquet differs in run {i}");
        assert!(o.2 == outs[0].2, "summary.json differs in run {i}");
        assert!(o.3 == outs[0].3, "deadbeat.csv differs in run {i}");
    }
}

/// The robust verdict's perturbed runs run on flat ground only by default (`--perturb-on flat`):
/// the rows of the rough terrains then carry no perturbed counts, those of terrain 1 do, and the
/// plain runs are the same as with `--perturb-on all`. `--perturb-on family` adds them on rough
/// ground for the gaits of a neutral family (SLIP, symmetric MD-SLIP), there the same as `all`'s,
/// and never for TD-SLIP, whose gaits are isolated.
#[test]
fn perturbed_runs_run_on_flat_ground_unless_asked_for_everywhere() {
    let (a, b, c) = (tmp("perturb-flat"), tmp("perturb-all"), tmp("perturb-family"));
    run_ok(&small(&a, &[]));
    run_ok(&small(&b, &["--perturb-on", "all"]));
    run_ok(&small(&c, &["--perturb-on", "family"]));
    let rows = |d: &Path| -> Vec<csv::StringRecord> {
        csv::Reader::from_path(d.join("rough-sweep.csv")).expect("csv").records().map(|r| r.expect("row")).collect()
    };
    let header = csv::Reader::from_path(a.join("rough-sweep.csv")).expect("csv").headers().expect("header").clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    let (model, terrain, falls, steps) = (col("model"), col("terrain"), col("perturbed_falls"), col("steps_rough"));
    let (fa, fb, fc) = (rows(&a), rows(&b), rows(&c));
    assert_eq!(fa.len(), fb.len());
    assert_eq!(fa.len(), fc.len());
    let (mut perturbed_rough, mut family_rough) = (0, 0);
    for ((x, y), z) in fa.iter().zip(&fb).zip(&fc) {
        assert_eq!(x[steps], y[steps], "plain runs agree");
        assert_eq!(x[steps], z[steps], "plain runs agree");
        if &x[terrain] == "1" {
            assert_eq!(x[falls], y[falls], "terrain 1 runs its perturbed runs in both readings");
            assert_eq!(x[falls], z[falls], "terrain 1 runs its perturbed runs under family too");
        } else {
            assert_eq!(&x[falls], "", "no perturbed runs on rough ground by default");
            perturbed_rough += usize::from(!y[falls].is_empty());
            if &z[model] == "td-slip" {
                assert_eq!(&z[falls], "", "TD-SLIP's gaits are no family");
            } else {
                assert_eq!(z, y, "a family's rows under family are all's");
                family_rough += usize::from(!z[falls].is_empty());
            }
        }
    }
    assert!(perturbed_rough > 0, "--perturb-on all runs them on rough ground");
    assert!(family_rough > 0, "--perturb-on family runs them on rough ground for SLIP and MD-SLIP");
    let manifest = String::from_utf8_lossy(&read(&a.join("sweep.json"))).to_string();
    assert!(manifest.contains("\"perturb_on\": \"flat\""), "{manifest}");
    let manifest = String::from_utf8_lossy(&read(&c.join("sweep.json"))).to_string();
    assert!(manifest.contains("\"perturb_on\": \"family\""), "{manifest}");
    let _ = (std::fs::remove_dir_all(&a), std::fs::remove_dir_all(&b), std::fs::remove_dir_all(&c));
}

/// `--md-gait symmetric` is today's sweep, byte for byte (and its manifest, so old stores
/// resume); `--md-gait optimal` holds eq. 43's gaits: other controls, a manifest that says so,
/// and more MD-SLIP runs back at their initial apex after rough ground (paper 2, Table 6).
#[test]
fn the_md_slip_gait_is_a_sweep_option() {
    let (a, b, c) = (tmp("md-default"), tmp("md-symmetric"), tmp("md-optimal"));
    let md = ["--models", "md-slip", "--json"];
    run_ok(&small(&a, &md));
    run_ok(&small(&b, &[&md[..], &["--md-gait", "symmetric"]].concat()));
    let out = run_ok(&small(&c, &[&md[..], &["--md-gait", "optimal"]].concat()));
    assert_eq!(read(&a.join("rough-sweep.csv")), read(&b.join("rough-sweep.csv")));
    assert_eq!(read(&a.join("sweep.json")), read(&b.join("sweep.json")));
    assert_ne!(read(&a.join("rough-sweep.csv")), read(&c.join("rough-sweep.csv")));
    assert!(String::from_utf8_lossy(&read(&c.join("sweep.json"))).contains("\"md_gait\": \"optimal\""));
    let summary = |d: &Path| -> serde_json::Value {
        serde_json::from_slice(&read(&d.join("summary.json"))).expect("summary.json")
    };
    let printed: serde_json::Value = serde_json::from_slice(&out.stdout).expect("--json");
    let returned = |v: &serde_json::Value, t: &str| v["md-slip"][t]["returned_pct"].as_f64().expect("returned_pct");
    assert!(printed["md-slip"]["3"]["periodic_pct"].as_f64().is_some());
    assert_eq!(returned(&printed, "3"), returned(&summary(&c), "3"));
    assert!(
        returned(&summary(&c), "3") > returned(&summary(&a), "3") + 20.0,
        "optimal {} vs symmetric {}",
        returned(&summary(&c), "3"),
        returned(&summary(&a), "3")
    );
    let bad = hoplab(&["rough-sweep", "--md-gait", "best", "--out", "/tmp/never"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("optimal"), "{}", String::from_utf8_lossy(&bad.stderr));
    for d in [a, b, c] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A terrain profile given as a file runs as terrain 8 beside the paper's: paper terrain 3
/// written out as data gives terrain 3's rows, bit for bit, in both sweeps; its data go into the
/// manifest; a bad profile is refused with the field named.
#[test]
fn sweeps_run_on_terrain_profiles_given_as_files() {
    let dir = tmp("profile-files");
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("terrain-3.json");
    let profile = hoplab::ground::Profile::paper(3).expect("terrain 3");
    std::fs::write(&file, serde_json::to_string(&profile).expect("json")).expect("write");
    let f = file.display().to_string();
    for command in ["rough-sweep", "deadbeat"] {
        let out = dir.join(command);
        let o = out.display().to_string();
        let args =
            [command, "--grid", "4x4", "--steps", "40", "--terrains", "3", "--terrain-file", &f, "--out", &o, "--json"];
        let printed = hoplab(&args);
        assert!(printed.status.success(), "{}", String::from_utf8_lossy(&printed.stderr));
        let name = if command == "rough-sweep" { "rough-sweep.csv" } else { "deadbeat.csv" };
        let mut reader = csv::Reader::from_path(out.join(name)).expect("csv");
        let header = reader.headers().expect("header").clone();
        let t = header.iter().position(|h| h == "terrain").expect("terrain column");
        let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.expect("row")).collect();
        let strip = |r: &csv::StringRecord| -> Vec<String> {
            r.iter().enumerate().filter(|(i, _)| *i != t).map(|(_, v)| v.to_string()).collect()
        };
        let (three, eight): (Vec<_>, Vec<_>) = rows.iter().partition(|r| &r[t] == "3");
        assert!(!three.is_empty() && three.len() == eight.len(), "{command}: {} vs {}", three.len(), eight.len());
        assert!(eight.iter().all(|r| &r[t] == "8"));
        for (a, b) in three.iter().zip(&eight) {
            assert_eq!(strip(a), strip(b), "{command}: terrain 8 (the file) runs as terrain 3");
        }
        let manifest = String::from_utf8_lossy(&read(&out.join("sweep.json"))).to_string();
        assert!(manifest.contains("terrain_profiles") && manifest.contains("harmonics"), "{manifest}");
        let json: serde_json::Value = serde_json::from_slice(&printed.stdout).expect("--json");
        assert!(json["slip"]["8"].is_object(), "{command}: terrain 8 in the summary");
        // An ensemble redraws the paper's terrains, not files: refused before any work.
        let o = dir.join(format!("{command}-ensemble")).display().to_string();
        let both = hoplab(&[command, "--grid", "2x2", "--ensemble", "2", "--terrain-file", &f, "--out", &o]);
        let err = String::from_utf8_lossy(&both.stderr);
        assert!(!both.status.success() && err.contains("ensemble"), "{command}: {err}");
        assert!(!dir.join(format!("{command}-ensemble")).join("chunks").exists(), "{command}: no chunk written");
    }
    std::fs::write(&file, r#"{"kind": "harmonics", "mean": 0.0, "period": -1.0, "terms": []}"#).expect("write");
    let o = dir.join("bad").display().to_string();
    let bad = hoplab(&["rough-sweep", "--grid", "2x2", "--terrain-file", &f, "--out", &o]);
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("period") && err.contains("terrain-3.json"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The readings of Sect. 5 that the paper leaves open are options whose manifests say so (and
/// whose defaults write none of them, so today's stores resume); bad values name their flag.
#[test]
fn sect5_readings_are_options_in_the_manifest() {
    let dir = tmp("readings");
    let cases: [(&str, &[&str], &str); 3] = [
        ("rough-sweep", &["--rest-from", "ground"], "\"rest_from\": \"ground\""),
        ("rough-sweep", &["--td-precision", "1e-6", "--models", "td-slip"], "\"td_precision\": 1e-6"),
        ("deadbeat", &["--apex-height", "ground"], "\"apex_height\": \"ground\""),
    ];
    for (i, (command, extra, key)) in cases.iter().enumerate() {
        let out = dir.join(format!("case-{i}")).display().to_string();
        let mut args = vec![*command, "--grid", "3x3", "--steps", "20", "--terrains", "6", "--out", &out];
        args.extend_from_slice(extra);
        let o = hoplab(&args);
        assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        let manifest = String::from_utf8_lossy(&read(&Path::new(&out).join("sweep.json"))).to_string();
        assert!(manifest.contains(key), "{key} in {manifest}");
    }
    let default = dir.join("default").display().to_string();
    let o = hoplab(&["deadbeat", "--grid", "2x2", "--steps", "5", "--terrains", "6", "--out", &default]);
    assert!(o.status.success());
    let manifest = String::from_utf8_lossy(&read(&Path::new(&default).join("sweep.json"))).to_string();
    for key in ["apex_height", "rest_from", "td_precision", "md_gait", "terrain_profiles"] {
        assert!(!manifest.contains(key), "{key} in a default manifest");
    }
    let bad = hoplab(&["rough-sweep", "--td-precision", "0.5", "--out", &default]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("td-precision"));
    let bad = hoplab(&["deadbeat", "--apex-height", "hip", "--out", &default]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("ground"));
    let _ = std::fs::remove_dir_all(&dir);
}
