//! The `hoplab` binary end to end: answers against the reference values, files written, and
//! every error path a clear message with a non-zero exit and no panic.

use std::path::PathBuf;
use std::process::{Command, Output};

fn hoplab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hoplab")).args(args).output().expect("run hoplab")
}

fn reference() -> serde_json::Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/reference-values.json");
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hoplab-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn apex_json_agrees_with_reference_values_to_1e_8() {
    let refv = reference();
    let mut worst = 0.0f64;
    for row in refv["slip_apex_map"]["rows"].as_array().unwrap() {
        let f = |k: &str| row[k].as_f64().unwrap();
        let model = if f("c") == 0.0 { "slip" } else { "dissipative-slip" };
        let (z, vy, th, c) =
            (f("za0").to_string(), f("yd0").to_string(), f("theta_td").to_string(), f("c").to_string());
        let out = hoplab(&[
            "apex", "--model", model, "--k", "36", "--c", &c, "--z", &z, "--vy", &vy, "--theta", &th, "--json",
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let status = row["status"].as_str().unwrap();
        if status == "ok" {
            assert_eq!(j["outcome"], "apex");
            let dz = (j["z"].as_f64().unwrap() - f("za1")).abs();
            let dv = (j["vy"].as_f64().unwrap() - f("yd1")).abs();
            let dy = (j["y"].as_f64().unwrap() - f("dy_stride")).abs();
            assert!(dz < 1e-8 && dv < 1e-8 && dy < 1e-8, "{row}: {dz:e} {dv:e} {dy:e}");
            worst = worst.max(dz).max(dv);
        } else {
            assert_eq!(j["outcome"], "fall");
            assert_eq!(j["fall_code"], status);
            assert!(j["fall_reason"].as_str().unwrap().len() > 10);
        }
        for key in ["t", "y", "z", "ydot", "zdot", "r", "theta", "rdot", "thetadot"] {
            assert!(j["touchdown"][key].is_number() && j["liftoff"][key].is_number(), "{key}");
        }
        assert!((j["stance_time"].as_f64().unwrap() - f("t_stance")).abs() < 1e-8);
    }
    eprintln!("hoplab apex vs reference: worst |dz|, |dvy| = {worst:.2e}");
}

#[test]
fn apex_runs_many_strides_at_a_fixed_point() {
    let out = hoplab(&[
        "apex",
        "--model",
        "md-slip",
        "--z",
        "1.02",
        "--vy",
        "2.3",
        "--theta",
        "0.49531462848264696",
        "--strides",
        "20",
        "--json",
    ]);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["strides_completed"], 20);
    // The symmetric MD-SLIP gait is periodic but neutrally stable along the gait family: it
    // drifts only by accumulated rounding.
    assert!((j["z"].as_f64().unwrap() - 1.02).abs() < 1e-6, "{j}");
}

fn assert_clean_error(args: &[&str], needle: &str) {
    let out = hoplab(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(err.to_lowercase().contains(&needle.to_lowercase()), "{args:?}: expected '{needle}' in: {err}");
}

#[test]
fn bad_input_gives_clear_errors_never_panics() {
    let base = ["apex", "--model", "slip", "--z", "1.1", "--vy", "0.5", "--theta", "0.1"];
    let with = |extra: &[&'static str]| -> Vec<&'static str> {
        let mut v: Vec<&str> = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    assert_clean_error(&["apex", "--model", "slip", "--vy", "0.5", "--theta", "0.1"], "--z");
    assert_clean_error(&with(&["--k", "-36"]), "k = -36: must be greater than zero");
    assert_clean_error(&with(&["--k", "0"]), "k = 0: must be greater than zero");
    assert_clean_error(&with(&["--k", "NaN"]), "finite");
    assert_clean_error(&["apex", "--model", "slip", "--z", "NaN", "--vy", "0.5", "--theta", "0.1"], "z = NaN");
    assert_clean_error(&["apex", "--model", "slip", "--z", "1.1", "--vy", "inf", "--theta", "0.1"], "vy = inf");
    assert_clean_error(
        &["apex", "--model", "slip", "--z", "1.1", "--vy", "0.5", "--theta", "2.0"],
        "between -pi/2 and pi/2",
    );
    assert_clean_error(
        &["apex", "--model", "slip", "--z", "0.9", "--vy", "0.5", "--theta", "0.1"],
        "below the leg's reach",
    );
    assert_clean_error(&["apex", "--model", "slip", "--z", "-1", "--vy", "0.5", "--theta", "0.1"], "greater than zero");
    assert_clean_error(&with(&["--c", "0.5"]), "dissipative-slip");
    // Absurd finite values are refused with the valid range, never run for ever.
    assert_clean_error(
        &["fixed-point", "--model", "slip", "--k", "1e308", "--z", "1.4657", "--vy", "2.5015", "--json"],
        "k = 1e308: must be at most 1e5",
    );
    assert_clean_error(
        &[
            "trajectory",
            "--model",
            "td-slip",
            "--z",
            "1e20",
            "--vy",
            "2.81",
            "--theta",
            "0.00308",
            "--out",
            "/tmp/hoplab-x",
        ],
        "z = 1e20: must be at most 1e3",
    );
    assert_clean_error(&["drop", "--ball", "1", "--ground", "rigid"], "--ground: rigid: a drop needs compliant ground");
    assert_clean_error(
        &["reproduce", "--only", "nonsense", "--out", "/tmp/hoplab-x"],
        "--only \"nonsense\" matches no entry",
    );
    assert_clean_error(&with(&["--c", "-0.5"]), "must not be negative");
    assert_clean_error(&with(&["--alpha", "0.3"]), "TD-SLIP");
    assert_clean_error(&with(&["--strides", "0"]), "give 1 to 1000000 strides");
    assert_clean_error(&with(&["--rtol", "0"]), "--rtol");
    assert_clean_error(
        &["apex", "--model", "unicycle", "--z", "1.1", "--vy", "0.5", "--theta", "0.1"],
        "invalid value",
    );
    let trajectory = |extra: &[&str], out: &str| -> Vec<String> {
        let base = ["trajectory", "--model", "slip", "--z", "1.1", "--vy", "0.5", "--theta", "0.1", "--out", out];
        base.iter().chain(extra).map(|s| s.to_string()).collect()
    };
    let refuse = |args: Vec<String>, needle: &str| {
        assert_clean_error(&args.iter().map(String::as_str).collect::<Vec<_>>(), needle)
    };
    refuse(trajectory(&[], "/proc/forbidden/dir"), "error");
    assert_clean_error(
        &["reproduce", "--only", "no-such-entry", "--out", tmp("only").to_str().unwrap()],
        "matches no entry",
    );
    // Work bounds (found by tests/fuzz/cli_fuzz.py: these allocated terabytes and aborted).
    assert_clean_error(&with(&["--strides", "4294967296"]), "give 1 to 1000000 strides");
    refuse(trajectory(&["--dt", "1e-308"], tmp("tiny-dt").to_str().unwrap()), "give dt >=");
}

#[test]
fn a_fall_is_an_answer_not_an_error() {
    let out = hoplab(&["apex", "--model", "slip", "--z", "1.1", "--vy", "0.5", "--theta", "0.4", "--json"]);
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["outcome"], "fall");
    assert_eq!(j["fall_code"], "backward");
}

#[test]
fn trajectory_writes_csv_and_plots() {
    let dir = tmp("traj");
    let out = hoplab(&[
        "trajectory",
        "--model",
        "td-slip",
        "--z",
        "1.3",
        "--vy",
        "1.5",
        "--theta",
        "0.35",
        "--alpha",
        "0.3",
        "--strides",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in ["trajectory.csv", "strides.csv", "trajectory.png", "trajectory.svg"] {
        let meta = std::fs::metadata(dir.join(f)).unwrap_or_else(|_| panic!("{f} missing"));
        assert!(meta.len() > 500, "{f} too small");
    }
    let mut rdr = csv::Reader::from_path(dir.join("trajectory.csv")).unwrap();
    let headers = rdr.headers().unwrap().clone();
    let it = headers.iter().position(|h| h == "t").unwrap();
    let iz = headers.iter().position(|h| h == "z").unwrap();
    let mut last = f64::NEG_INFINITY;
    let mut n = 0;
    for rec in rdr.records() {
        let rec = rec.unwrap();
        let t: f64 = rec[it].parse().unwrap();
        let z: f64 = rec[iz].parse().unwrap();
        assert!(t >= last - 1e-12, "time goes back: {t} after {last}");
        assert!(z > 0.0);
        last = t;
        n += 1;
    }
    assert!(n > 100);
    let strides = std::fs::read_to_string(dir.join("strides.csv")).unwrap();
    assert_eq!(strides.lines().count(), 4, "{strides}");
    let svg = std::fs::read_to_string(dir.join("trajectory.svg")).unwrap();
    assert!(svg.contains("body path") && svg.contains("[r0]"));
}

#[test]
fn reproduce_quick_writes_a_passing_report() {
    let dir = tmp("repro");
    let out = hoplab(&["reproduce", "--quick", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for id in ["paper2-fig2", "paper2-fig3", "paper2-mdslip-symmetric", "paper2-mdslip-asymmetric"] {
        assert!(md.contains(&format!("## {id}")), "{id} missing");
        assert!(dir.join(format!("{id}.png")).exists() && dir.join(format!("{id}.svg")).exists());
    }
    assert!(!md.contains("ERROR"));
    // The animations: each entry's page written and linked from report.md and report.html.
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    for id in ["paper1-fig4", "paper1-fig10", "paper1-fig12", "paper2-fig2"] {
        let page = format!("animations/{id}/animation.html");
        assert!(dir.join(&page).exists() && md.contains(&page) && html.contains(&format!("href=\"{page}\"")), "{page}");
    }
    // The open deviations in quick mode (docs/paper-deviations.md): Table 7's terrain-6 pattern,
    // which no reading reproduces; x-MP-II as printed, whose speed falls short; Raibert's speed in
    // Fig. 2, which settles above the command; every other check passes.
    for section in md.split("\n## ").skip(1) {
        for line in section.lines().filter(|l| l.contains("| FAIL |")) {
            let known = (section.starts_with("paper2-table7") && line.contains("terrain 6 has the lowest mean P_a"))
                || (section.starts_with("paper1-fig10") && line.contains("as printed"))
                || (section.starts_with("paper1-fig2") && line.contains("converges faster"));
            assert!(known, "unexpected FAIL in {}: {line}", &section[..40.min(section.len())]);
        }
    }
    let strict = hoplab(&["reproduce", "--only", "paper2-table7", "--strict", "--out", dir.to_str().unwrap()]);
    assert_eq!(strict.status.code(), Some(2), "--strict fails on a failed check");
}

/// Paper 1's maps (issue 14): the set-point map's cells, some fallen and some not, x-MP-II on
/// target at Fig. 10's set point on every ground; Fig. 10 with the mapped Raibert gains falls on
/// the moderate ground while x-MP-II stays within 1 % / 2 %.
#[test]
fn setpoint_map_and_fig10_tell_where_the_controllers_work() {
    let dir = tmp("setpoint-map");
    let j = json(&["run", &scenario("paper1-setpoint-map.toml"), "--out", dir.to_str().unwrap(), "--json"]);
    let cells = j["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 3 * 3 * 45);
    let fell = cells.iter().filter(|c| c["fell"].as_bool().unwrap()).count();
    assert!(fell > 30 && fell < cells.len() - 30, "{fell} fallen");
    for g in ["stiff", "moderate", "soft"] {
        let c = cells
            .iter()
            .find(|c| {
                c["controller"] == "x-mp-ii"
                    && c["ground"] == g
                    && c["xdot_des"] == 0.8
                    && (c["h_des"].as_f64().unwrap() - 0.33).abs() < 1e-9
            })
            .unwrap();
        assert!(!c["fell"].as_bool().unwrap() && c["h_err_pct"].as_f64().unwrap().abs() < 1.0, "{c}");
    }
    assert!(dir.join("cells.csv").exists() && dir.join("map-8-x-mp-ii-soft.png").exists());
    let dir = tmp("fig10-json");
    let j = json(&["run", &scenario("paper1-fig10.toml"), "--out", dir.to_str().unwrap(), "--json"]);
    let regions = j["regions"].as_array().unwrap();
    let r = |c: &str, i: u64| regions.iter().find(|r| r["controller"] == c && r["region"] == i).unwrap();
    assert_eq!(r("raibert", 1)["fell"], true);
    for i in 0..3 {
        let x = r("x-mp-ii", i);
        let err = |m: &str, d: &str| (x[m].as_f64().unwrap() / x[d].as_f64().unwrap() - 1.0).abs();
        assert!(x["fell"] == false && err("h_mean", "h_des") < 0.01 && err("xdot_mean", "xdot_des") < 0.02, "{x}");
    }
}

/// The Monte-Carlo scenario (issue 14): run twice, the same object (wall time aside); at least
/// three levels, each with success_pct, the noiseless one not below the noisiest.
#[test]
fn noise_runs_are_reproducible() {
    let run = |tag: &str| {
        let mut j = json(&["run", &scenario("paper1-noise.toml"), "--out", tmp(tag).to_str().unwrap(), "--json"]);
        j.as_object_mut().unwrap().remove("seconds");
        j
    };
    let (a, b) = (run("noise-a"), run("noise-b"));
    assert_eq!(a, b);
    let levels = a["levels"].as_array().unwrap();
    assert!(levels.len() >= 3);
    let first = levels.iter().find(|l| l["controller"] == "x-mp-ii").unwrap();
    let last = levels.iter().rev().find(|l| l["controller"] == "x-mp-ii").unwrap();
    assert!(first["success_pct"].as_f64().unwrap() >= last["success_pct"].as_f64().unwrap());
    assert!(levels.iter().all(|l| l["h_err_pct"]["mean"].is_number() || l["success_pct"] == 0.0));
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = hoplab(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn fixed_point_json_gaits_return_to_the_target() {
    let refv = reference();
    for row in refv["slip_fixed_points"]["rows"].as_array().unwrap() {
        let f = |k: &str| row[k].as_f64().unwrap().to_string();
        let j = json(&["fixed-point", "--model", "slip", "--z", &f("za"), "--vy", &f("yd"), "--json"]);
        let gaits = j["fixed_points"].as_array().unwrap();
        let want = row["theta_td"].as_f64().unwrap();
        let g =
            gaits.iter().find(|g| (g["theta"].as_f64().unwrap() - want).abs() < 1e-9).expect("reference gait found");
        assert!(g["residual"].as_f64().unwrap() <= 1e-9);
        assert_eq!(g["stable"], row["stable"]);
        assert_eq!(g["eigenvalues"].as_array().unwrap().len(), 2);
        assert!(g["eigenvalues"][0][1].is_number());
    }
    let md = json(&["fixed-point", "--model", "md-slip", "--z", "1.02", "--vy", "2.3", "--json"]);
    let g = &md["fixed_points"][0];
    assert!((g["theta"].as_f64().unwrap() - 0.49531462848264696).abs() < 1e-9);
    assert_eq!(g["c0"], 0.0);
    // The Jacobian is exact by default; --fd gives the paper's forward differences, whose
    // eigenvalue agrees to the difference's accuracy (1e-5).
    let method = g["jacobian_method"].as_str().unwrap();
    assert!(method.contains("variational"), "{method}");
    let lam = |v: &serde_json::Value| v["fixed_points"][0]["eigenvalues"][1][0].as_f64().unwrap();
    let fd = json(&["fixed-point", "--model", "md-slip", "--z", "1.02", "--vy", "2.3", "--json", "--fd"]);
    assert!(fd["fixed_points"][0]["jacobian_method"].as_str().unwrap().contains("forward difference"));
    assert!((lam(&md) - 0.3672584250188825).abs() < 1e-7 && (lam(&fd) - lam(&md)).abs() < 1e-5, "{md} {fd}");
    let td = json(&["fixed-point", "--model", "td-slip", "--z", "1.3", "--vy", "1.5", "--json"]);
    for g in td["fixed_points"].as_array().unwrap() {
        assert!(g["alpha"].as_f64().unwrap() > 0.0 && g["residual"].as_f64().unwrap() <= 1e-9);
    }
    let asym = json(&["fixed-point", "--model", "md-slip", "--z", "1.02", "--vy", "2.3", "--theta", "0.52", "--json"]);
    assert!(asym["fixed_points"][0]["residual"].as_f64().unwrap() <= 1e-9);
    // No periodic gait is an answer with a reason, not an error.
    let none = json(&["fixed-point", "--model", "dissipative-slip", "--z", "1.02", "--vy", "2.3", "--json"]);
    assert_eq!(none["fixed_points"].as_array().unwrap().len(), 0);
    assert!(none["reason"].as_str().unwrap().contains("loses energy"));
}

/// With --json every command prints one JSON document: a stability map its summary, an
/// unfinished sweep an object saying so.
#[test]
fn json_is_printed_by_maps_and_unfinished_sweeps() {
    let dir = tmp("map-json");
    let v = json(&["stability-map", "--model", "slip", "--grid", "3x4", "--out", dir.to_str().unwrap(), "--json"]);
    assert_eq!(v["maps"][0]["cells"], 12, "{v}");
    assert!(dir.join("summary.json").exists());
    let sweep = tmp("partial-json");
    let out = Command::new(env!("CARGO_BIN_EXE_hoplab"))
        .args(["rough-sweep", "--grid", "4x4", "--steps", "20", "--terrains", "2", "--chunk", "1", "--json"])
        .args(["--out", sweep.to_str().unwrap()])
        .env("HOPLAB_STOP_AFTER_CHUNKS", "1")
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["complete"], false, "{v}");
}

#[test]
fn stability_map_writes_tables_and_plots() {
    let dir = tmp("map");
    let out = hoplab(&[
        "stability-map",
        "--model",
        "md-slip",
        "--versus",
        "slip",
        "--grid",
        "5x6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for f in [
        "md-slip.csv",
        "md-slip.parquet",
        "slip.csv",
        "slip.parquet",
        "md-slip-stability.png",
        "md-slip-theta.svg",
        "md-slip-vs-slip.png",
        "md-slip-vs-slip.svg",
    ] {
        assert!(std::fs::metadata(dir.join(f)).map(|m| m.len() > 100).unwrap_or(false), "{f}");
    }
    let mut rdr = csv::Reader::from_path(dir.join("md-slip.csv")).unwrap();
    let headers = rdr.headers().unwrap().clone();
    for h in ["z_a", "ydot_a", "theta_td", "eig1_re", "eig2_im", "stable", "reason"] {
        assert!(headers.iter().any(|x| x == h), "{h}");
    }
    assert_eq!(rdr.records().count(), 30);
    // Parquet magic bytes at both ends.
    let pq = std::fs::read(dir.join("md-slip.parquet")).unwrap();
    assert_eq!(&pq[..4], b"PAR1");
    assert_eq!(&pq[pq.len() - 4..], b"PAR1");
}

#[test]
fn bad_map_and_fixed_point_requests_give_clear_errors() {
    let out = tmp("badmap");
    let o = out.to_str().unwrap();
    assert_clean_error(&["stability-map", "--model", "slip", "--grid", "0x10", "--out", o], "no cells");
    assert_clean_error(&["stability-map", "--model", "slip", "--grid", "ten", "--out", o], "NZxNVY");
    assert_clean_error(
        &["stability-map", "--model", "slip", "--grid", "3x3", "--z-min", "0.5", "--out", o],
        "--z-min = 0.5",
    );
    assert_clean_error(&["stability-map", "--model", "unicycle", "--grid", "3x3", "--out", o], "invalid value");
    assert_clean_error(&["stability-map", "--model", "slip", "--grid", "3x3", "--out", "/proc/forbidden"], "--out");
    assert_clean_error(
        &["stability-map", "--model", "dissipative-slip", "--grid", "3x3", "--out", o],
        "no periodic gait",
    );
    assert_clean_error(&["fixed-point", "--model", "slip", "--z", "0.9", "--vy", "1"], "at least the leg rest length");
    assert_clean_error(&["fixed-point", "--model", "slip", "--z", "1.2", "--vy", "1", "--theta", "0.3"], "--theta");
}

#[test]
fn optimize_gait_follows_the_family_and_rejects_other_models() {
    let dir = tmp("opt");
    let out =
        hoplab(&["optimize-gait", "--model", "md-slip", "--z", "1.02", "--vy", "2.3", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("eq. 43 optimum") && text.contains("largest stable theta_td"), "{text}");
    for f in ["md-slip-family.csv", "md-slip-family.parquet", "md-slip-family.png", "md-slip-family.svg"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    assert_clean_error(
        &["optimize-gait", "--model", "slip", "--z", "1.02", "--vy", "2.3", "--out", dir.to_str().unwrap()],
        "md-slip",
    );
    assert_clean_error(&["optimize-gait", "--model", "md-slip", "--out", dir.to_str().unwrap()], "--grid");
    assert_clean_error(
        &["optimize-gait", "--model", "md-slip", "--grid", "0x3", "--out", dir.to_str().unwrap()],
        "no cells",
    );
}

#[test]
fn terrains_load_from_paper_ids_and_files() {
    let dir = tmp("terrain-files");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("step.csv");
    std::fs::write(&csv, "y,height\n-10,0\n1.9,0\n2.0,0.3\n30,0.3\n").unwrap();
    let json = dir.join("waves.json");
    std::fs::write(&json, r#"{"kind": "harmonics", "mean": 0.0, "period": 10.0, "terms": [[1, 0.05, 0.0]]}"#).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"kind": "table", "y": [0, 0], "height": [0, 1], "periodic": false}"#).unwrap();
    let apex_z = |terrain: &str| -> f64 {
        let out = hoplab(&[
            "apex",
            "--model",
            "md-slip",
            "--z",
            "1.3",
            "--vy",
            "1.5",
            "--theta",
            "0.45",
            "--strides",
            "5",
            "--terrain",
            terrain,
            "--json",
        ]);
        assert!(out.status.success(), "{terrain}: {}", String::from_utf8_lossy(&out.stderr));
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        j["z"].as_f64().unwrap()
    };
    let flat = apex_z("flat");
    // The step and the waves change the run; paper terrain 1 is the flat ground.
    let step = apex_z(csv.to_str().unwrap());
    assert!((step - flat).abs() > 1e-3, "flat {flat}, step {step}");
    assert!((apex_z(json.to_str().unwrap()) - flat).abs() > 1e-6);
    assert!((apex_z("1") - flat).abs() < 1e-12);
    for (spec, needle) in [(bad.to_str().unwrap(), "abscissae"), ("9", "terrains 1 to 7"), ("/no/such.csv", "readable")]
    {
        let out =
            hoplab(&["apex", "--model", "slip", "--z", "1.3", "--vy", "1.5", "--theta", "0.4", "--terrain", spec]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{spec}: {err}");
        assert!(err.contains("--terrain") && err.contains(needle), "{spec}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_body_drop_json_reports_recompressions() {
    let out = hoplab(&[
        "drop",
        "--ground",
        "viscoplastic",
        "--kg",
        "1e6",
        "--a",
        "0.5",
        "--beta",
        "1",
        "--upper",
        "4",
        "--lower",
        "0.1",
        "--k",
        "12000",
        "--length",
        "0.3",
        "--height",
        "0.01",
        "--leg-damping",
        "3",
        "--json",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in
        ["recompressions", "rebounds", "residual_depth", "max_depth", "max_force", "energy_lost", "impact_duration"]
    {
        assert!(j[k].is_number(), "{k}: {j}");
    }
    assert_eq!(j["recompressions"], 5);
}

#[test]
fn ball_drop_json_has_the_named_fields_and_bad_grounds_are_refused() {
    let out = hoplab(&["drop", "--ball", "1", "--height", "0.5", "--kg", "8e4", "--lambda", "2", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in
        ["recompressions", "rebounds", "residual_depth", "max_depth", "max_force", "energy_lost", "impact_duration"]
    {
        assert!(j[k].is_number(), "{k}: {j}");
    }
    // The shared notes' reference (lambda = 2): permanent depth 9.3215 mm, 3.4919 J.
    assert!((j["residual_depth"].as_f64().unwrap() - 0.009321488065396294).abs() < 1e-9);
    assert!((j["energy_lost"].as_f64().unwrap() - 3.4918929298030292).abs() < 1e-6);
    for (args, needle) in [
        (vec!["drop", "--ball", "-1"], "--ball"),
        (vec!["drop", "--ball", "1", "--kg", "0"], "--kg"),
        (vec!["drop", "--ball", "1", "--n", "0"], "--n"),
        (vec!["drop", "--ball", "1", "--lambda", "0.5"], "--lambda"),
        (vec!["drop", "--ball", "1", "--height", "0"], "--height"),
        (vec!["drop"], "--ball"),
        (vec!["drop", "--upper", "4"], "--lower"),
        (vec!["drop", "--upper", "4", "--lower", "0.1", "--leg-damping", "-1"], "--leg-damping"),
    ] {
        let r = hoplab(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle) && !err.contains("panicked"), "{args:?}: {err}");
    }
}

fn scenario(name: &str) -> String {
    format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn run_writes_the_scenario_outputs_and_its_json_summary() {
    let dir = tmp("run-fig7");
    let out = hoplab(&["run", &scenario("paper1-fig7.toml"), "--out", dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for key in
        ["recompressions", "rebounds", "residual_depth", "max_depth", "max_force", "energy_lost", "impact_duration"]
    {
        assert!(runs[0][key].is_number(), "{key}");
    }
    assert_eq!(runs[0]["rebounds"], 0);
    assert_eq!(runs[1]["rebounds"], 1);
    assert_eq!(runs[1]["rebound_intervals"].as_array().unwrap().len(), 1);
    assert_eq!(std::fs::read(dir.join("summary.json")).unwrap(), out.stdout[..out.stdout.len() - 1].to_vec());
    for f in ["force-time.png", "force-time.svg"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let csvs =
        std::fs::read_dir(&dir).unwrap().filter(|e| e.as_ref().unwrap().path().extension() == Some("csv".as_ref()));
    assert_eq!(csvs.count(), 2);
}

#[test]
fn malformed_scenarios_fail_with_the_field_named() {
    let dir = tmp("run-bad");
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(scenario("paper1-fig5-6.toml")).unwrap();
    for (text, expect) in [
        ("kind = \"drops\"\ntitle = [1, 2", "TOML parse error"),
        (good.replace("height = 0.01", "height = 0.01\nhieght = 2.0").as_str(), "unknown field `hieght`"),
        (good.replace("upper = 4.0", "upper = -4.0").as_str(), "drop[0].upper = -4: must be greater than zero"),
        (good.replace("kind = \"drops\"", "kind = \"walk\"").as_str(), "kind"),
        (good.replace("recompressions = 5", "recompressionz = 5").as_str(), "drop[0].paper.recompressionz"),
    ] {
        let f = dir.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let out = hoplab(&["run", f.to_str().unwrap(), "--out", dir.join("out").to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(expect), "expected {expect:?} in: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}

#[test]
fn slide_scenario_reports_its_switches_and_refuses_mu_c_above_mu_s() {
    let dir = tmp("run-slide");
    let out = hoplab(&["run", &scenario("friction-block.toml"), "--out", dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = j["runs"].as_array().unwrap();
    // The closed form: stick until asin(mu_s m g / A) / w.
    let t1 = (0.6f64 * 2.0 * 9.81 / 14.0).asin() / 2.0;
    assert_eq!(runs[1]["state"], "slip+");
    assert!((runs[1]["t"].as_f64().unwrap() - t1).abs() < 1e-9);
    let text = std::fs::read_to_string(scenario("friction-block.toml")).unwrap().replace("mu_c = 0.5", "mu_c = 0.7");
    let f = dir.join("bad.toml");
    std::fs::write(&f, text).unwrap();
    let out = hoplab(&["run", f.to_str().unwrap(), "--out", dir.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("mu_c = 0.7") && err.contains("static"), "{err}");
}

#[test]
fn monopod_scenario_json_has_the_region_summary_and_bad_files_are_refused() {
    let dir = tmp("run-fig10");
    let out = hoplab(&["run", &scenario("paper1-fig10.toml"), "--out", dir.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let regions = j["regions"].as_array().unwrap();
    assert_eq!(regions.len(), 9, "3 controllers x 3 regions");
    for r in regions {
        for key in ["ground", "h_des", "xdot_des", "strides", "fell", "reached"] {
            assert!(!r[key].is_null(), "{key} in {r}");
        }
        // A region after a fall (Raibert's soft ground) has no means.
        for key in ["h_mean", "xdot_mean"] {
            assert_eq!(r[key].is_null(), r["reached"] == false, "{key} in {r}");
        }
    }
    for f in ["x-mp-ii-strides.csv", "x-mp-ii-strides.parquet", "raibert-strides.csv", "mp-strides.parquet", "apex.png"]
    {
        assert!(dir.join(f).exists(), "{f}");
    }
    let good = std::fs::read_to_string(scenario("paper1-fig10.toml")).unwrap();
    for (text, expect) in [
        ("kind = \"monopod\"\ntitle = ", "TOML parse error"),
        (
            good.replace("strides = 60", "strides = 60\nstrides_per_region = 20").as_str(),
            "unknown field `strides_per_region`",
        ),
        (good.replace("h_des = 0.33", "h_des = 0.25").as_str(), "region[1].h_des = 0.25"),
        (good.replace("[initial]", "[robot]\nbody_mass = -4.0\n\n[initial]").as_str(), "robot.body_mass = -4"),
        (good.replace("ground = \"soft\"", "ground = \"mud\"").as_str(), "unknown ground \"mud\""),
    ] {
        let f = dir.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let out = hoplab(&["run", f.to_str().unwrap(), "--out", dir.join("bad").to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(expect), "expected {expect:?} in: {err}");
    }
}

/// Issue 33: inputs that ran without end, panicked in a plot or planned gigabytes are refused
/// at plan time, exit 2, naming the field (and, from a file, its line), before any work.
#[test]
fn unbounded_and_non_finite_requests_are_refused_at_plan_time() {
    let dir = tmp("plan-refusals");
    std::fs::create_dir_all(&dir).unwrap();
    let edit = |file: &str, from: &str, to: &str| {
        let text = std::fs::read_to_string(scenario(file)).unwrap();
        assert!(text.contains(from), "{file}: {from}");
        let f = dir.join(format!("{}-{}.toml", file.trim_end_matches(".toml"), to.len()));
        std::fs::write(&f, text.replacen(from, to, 1)).unwrap();
        f.to_str().unwrap().to_string()
    };
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    for (file, expect) in [
        (edit("paper1-fig12.toml", "sample_dt = 1e-3", "sample_dt = 1e-300"), "line 19: solver.sample_dt = 1e-300"),
        (edit("robustness-basins.toml", "from = 1.01", "from = nan"), "line 8: scenario.states_z = NaN"),
        (edit("robustness-basins.toml", "from = 0.032", "from = -inf"), "scenario.states_vy = -inf"),
        (edit("robustness-mfpt.toml", "nodes = 1000", "nodes = 20000"), "scenario.nodes = 20000: the dense MFPT solve"),
        (
            edit("robustness-viability-td-slip.toml", "n = 60 }", "n = 100000 }"),
            "scenario.z = 100000: the transition map",
        ),
    ] {
        let started = std::time::Instant::now();
        let r = hoplab(&["run", &file, "--out", out]);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{file}: {err}");
        assert!(err.contains(expect), "{file}: expected {expect:?} in: {err}");
        assert!(started.elapsed().as_secs_f64() < 30.0, "{file}: refused only after {:?}", started.elapsed());
    }
    for (args, expect) in [
        (vec!["mfpt", "--nodes", "20000", "--refine"], "--nodes = 20000"),
        (
            vec![
                "viability",
                "--model",
                "td-slip",
                "--z",
                "0.5:2.5:20000",
                "--vy",
                "0.05:4:20000",
                "--theta",
                "0.1:1:30",
            ],
            "bytes, over the limit",
        ),
        (
            vec![
                "basins",
                "--model",
                "td-slip",
                "--z",
                "1.8",
                "--vy",
                "1.0",
                "--states-z",
                "nan:2:40",
                "--states-vy",
                "0:3:40",
            ],
            "finite",
        ),
        (vec!["stability-map", "--model", "slip", "--grid", "100000x100000"], "over the limit"),
    ] {
        let mut a = args.clone();
        a.extend(["--out", out]);
        let r = hoplab(&a);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: expected {expect:?} in: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
