//! A scenario or a study run into a folder: `DIR/summary.json`, the tables, the figures and the
//! page. The one route of `hoplab run FILE --out DIR`, of the CLI's study commands and of Python
//! `hoplab.run(FILE, out=DIR)`: each hands in the same [`Output`], so they write the same bytes.
//! A summary names its files inside the folder, so it reads the same wherever the folder is.

/// A finished outcome's value; a partial one is handed back as it is.
macro_rules! complete {
    ($outcome:expr) => {
        match $outcome {
            Outcome::Complete(r) => r,
            Outcome::Partial { present, total, stop } => return Ok(Outcome::Partial { present, total, stop }),
        }
    };
}

mod gaits;
mod paper1;
mod robustness;
mod sweeps;

pub use gaits::{
    apex, apex_report, apex_text, fixed_point, fixed_point_report, fixed_point_text, stability_map, ApexReport,
    FixedPointReport,
};
pub use robustness::{basins, mfpt, viability};
pub use sweeps::{deadbeat, rough_sweep};

use crate::report::output::Output;
use crate::scenario::{Paper2Scenario, RobustnessScenario, Scenario};
use crate::study::executor::{write_atomic, DirStore, Executor, Outcome, Progress, StudyError};
use crate::study::kinds::Kind;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// How a front end runs a study: where its figures and tables go, how progress shows, and the
/// executor's settings (shard, resume, threads, the interruption tests' chunk stop; `progress`
/// and `chunk` are set here per study). None of it changes the bytes.
#[derive(Clone, Copy)]
pub struct Front<'a> {
    pub output: &'a dyn Output,
    pub progress: &'a dyn Progress,
    pub exec: Executor<'a>,
    /// Units per chunk file of the studies whose config does not hold it; None: 20 states for
    /// viability, 50 cells for basins, 100 cells for stability-map, 20 cells or runs for
    /// setpoint-map and monte-carlo, one (sigma, policy) for mfpt, one run for paper 1's drops,
    /// hoppers and monopods. A sweep's config holds its own `chunk` (its manifest records it).
    pub chunk: Option<usize>,
}

/// What a run leaves besides its files: the summary (as written to `summary.json`) and the
/// human-readable report the CLI prints.
#[derive(Debug, Clone)]
pub struct Ran {
    pub summary: String,
    pub text: String,
}

/// Runs a scenario into `dir` (each route creates it); `name` is the file's name as paper 1's summaries record
/// it. `Partial` when the front's shard is done and other shards' chunks are missing.
pub fn run(scenario: &Scenario, name: &str, dir: &Path, front: &Front) -> Result<Outcome<Ran>> {
    match scenario {
        Scenario::Paper2(Paper2Scenario::RoughSweep(c)) => rough_sweep(c, dir, front),
        Scenario::Paper2(Paper2Scenario::Deadbeat(c)) => deadbeat(c, dir, front),
        Scenario::Paper2(Paper2Scenario::Apex(c)) => apex(c, dir),
        Scenario::Paper2(Paper2Scenario::FixedPoint(c)) => fixed_point(c, dir),
        Scenario::Paper2(Paper2Scenario::StabilityMap(c)) => stability_map(c, dir, front),
        Scenario::Robustness(RobustnessScenario::Viability(c)) => viability(c, dir, front),
        Scenario::Robustness(RobustnessScenario::Basins(c)) => basins(c, None, dir, front),
        Scenario::Robustness(RobustnessScenario::Mfpt(c)) => mfpt(c, dir, front),
        Scenario::Monopod(s) if s.map.is_some() => paper1::setpoint_map(s, name, dir, front),
        Scenario::Monopod(s) if s.monte_carlo.is_some() => paper1::monte_carlo(s, name, dir, front),
        _ => paper1::run(scenario, name, dir, front),
    }
}

/// Creates the output folder (every route starts here).
fn folder(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))
}

/// Writes `summary.json` and hands the run back.
fn finish(dir: &Path, summary: String, text: String) -> Result<Outcome<Ran>> {
    write_atomic(&dir.join("summary.json"), summary.as_bytes())?;
    Ok(Outcome::Complete(Ran { summary, text }))
}

/// Runs a chunked study in `dir`'s folder store on the front's executor, `chunk` units per file,
/// with progress over the units still to compute.
fn chunked<T, E: std::error::Error + Send + Sync + 'static>(
    front: &Front,
    dir: &Path,
    kind: Kind,
    units: usize,
    chunk: usize,
    unit: &str,
    study: impl FnOnce(&Executor, &DirStore) -> Result<Outcome<T>, E>,
) -> Result<Outcome<T>> {
    chunked_in(front, DirStore::new(dir, kind.name()), units, chunk, unit, study)
}

fn chunked_in<T, E: std::error::Error + Send + Sync + 'static>(
    front: &Front,
    store: DirStore,
    units: usize,
    chunk: usize,
    unit: &str,
    study: impl FnOnce(&Executor, &DirStore) -> Result<Outcome<T>, E>,
) -> Result<Outcome<T>> {
    if chunk == 0 {
        bail!("chunk = 0: give at least one unit per chunk");
    }
    let sized = Executor { chunk, progress: None, ..front.exec };
    front.progress.start(&store.name, sized.pending_units(&store, units) as u64, unit);
    let tick = |n: usize| front.progress.advance(n);
    let out = study(&Executor { progress: Some(&tick), ..sized }, &store);
    front.progress.finish();
    Ok(out?)
}

/// A paper-1 kind's runs as one batch of records, a unit per run (`Executor::run_records`,
/// `front.chunk` runs a chunk, default 1): resumable and shardable as every chunked study.
/// `scenario` identifies the batch in its manifest (the parsed scenario, printed).
fn records<R: serde::Serialize + serde::de::DeserializeOwned + Send>(
    front: &Front,
    dir: &Path,
    kind: Kind,
    scenario: &dyn std::fmt::Debug,
    units: usize,
    unit: &str,
    compute: impl Fn(usize) -> Result<Vec<R>> + Sync + Send,
) -> Result<Outcome<Vec<R>>> {
    let chunk = front.chunk.unwrap_or(1);
    let manifest = serde_json::json!({ "command": kind.name(), "hoplab": env!("CARGO_PKG_VERSION"), "scenario": format!("{scenario:?}"), "chunk": chunk });
    let compute = |u: usize| compute(u).map_err(|e| StudyError::Unit(e.into()));
    chunked_in(front, DirStore::new(dir, kind.name()).records(), units, chunk, unit, |e, s| {
        e.run_records(s, &manifest, units, compute)
    })
}

/// A summary as JSON with every object's keys in name order, nested ones too (the order
/// `serde_json::json!` gave these summaries before they had types: the same bytes).
fn sorted<T: serde::Serialize>(summary: &T) -> Result<String> {
    Ok(serde_json::to_string_pretty(&serde_json::to_value(summary)?)?)
}

/// The files as names inside `dir` (a summary's `files`).
fn names(dir: &Path, files: &[PathBuf]) -> Vec<PathBuf> {
    files.iter().map(|f| f.strip_prefix(dir).unwrap_or(f).to_path_buf()).collect()
}

/// The files, one per line, as the report lists them.
fn list(text: &mut String, files: &[PathBuf]) {
    for f in files {
        text.push_str(&format!("  {}\n", f.display()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::output::testing::Recorder;
    use crate::study::executor::Quiet;
    use std::sync::Mutex;

    fn run_quiet(s: &Scenario, name: &str, dir: &Path, rec: &Recorder) -> Result<Ran> {
        let front = Front { output: rec, progress: &Quiet, exec: Executor::default(), chunk: None };
        match run(s, name, dir, &front)? {
            Outcome::Complete(r) => Ok(r),
            Outcome::Partial { .. } => bail!("partial"),
        }
    }

    fn scenario(name: &str) -> Scenario {
        let path = format!("{}/../../scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
        Scenario::parse(&std::fs::read_to_string(path).unwrap()).unwrap()
    }

    /// The route writes summary.json itself (what it returns, byte for byte), its tables and
    /// page, and hands its figures to the front end; the block's first state is stick, every
    /// later switch time is increasing and the text lists each switch.
    #[test]
    fn a_slide_runs_into_its_folder_through_any_front_end() {
        let dir = std::env::temp_dir().join(format!("hoplab-run-slide-{}", std::process::id()));
        let rec = Recorder(Mutex::new(Vec::new()));
        let ran = run_quiet(&scenario("friction-block.toml"), "friction-block.toml", &dir, &rec).unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("summary.json")).unwrap(), ran.summary);
        for f in ["motion.csv", "switches.csv", "animation.html"] {
            assert!(dir.join(f).is_file(), "{f}");
        }
        assert_eq!(*rec.0.lock().unwrap(), vec!["figure friction".to_string()]);
        let v: serde_json::Value = serde_json::from_str(&ran.summary).unwrap();
        assert_eq!((v["kind"].as_str(), v["scenario"].as_str()), (Some("slide"), Some("friction-block.toml")));
        let runs = v["runs"].as_array().unwrap();
        assert!(runs.len() >= 3 && runs[0]["state"] == "stick");
        assert!(runs.windows(2).all(|w| w[0]["t"].as_f64() < w[1]["t"].as_f64()));
        assert_eq!(ran.text.matches(" -> ").count(), runs.len());
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Paper 2, Fig. 2 through the route: the conservative SLIP's stride from (1.02, 2.3) at the
    /// gait's touchdown angle returns to its apex (the fixed point) with its energy
    /// E = z + ydot^2 / 2; summary.json is the report, the page is written beside it.
    #[test]
    fn an_apex_scenario_runs_its_stride_into_the_folder() {
        let dir = std::env::temp_dir().join(format!("hoplab-run-apex-{}", std::process::id()));
        let rec = Recorder(Mutex::new(Vec::new()));
        let ran = run_quiet(&scenario("paper2-fig2.toml"), "x", &dir, &rec).unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("summary.json")).unwrap(), ran.summary);
        assert!(dir.join("animation.html").is_file());
        let v: serde_json::Value = serde_json::from_str(&ran.summary).unwrap();
        let (z, vy) = (v["z"].as_f64().unwrap(), v["vy"].as_f64().unwrap());
        assert_eq!((v["outcome"].as_str(), v["strides_completed"].as_u64()), (Some("apex"), Some(1)));
        assert!(((z + vy * vy / 2.0) - (1.02 + 2.3 * 2.3 / 2.0)).abs() < 1e-9, "energy: {z} {vy}");
        assert!((z - 1.02).abs() < 1e-6 && (vy - 2.3).abs() < 1e-6, "fixed point: {z} {vy}");
        assert!(ran.text.contains("1 of 1 strides completed"), "{}", ran.text);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Files of a folder, `"seconds": ...` masked (the one timing field of these summaries).
    fn masked_files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
        std::fs::read_dir(dir)
            .unwrap()
            .flatten()
            .filter(|e| e.path().is_file())
            .map(|e| (e.file_name().to_string_lossy().into_owned(), mask_seconds(&std::fs::read(e.path()).unwrap())))
            .collect()
    }

    fn mask_seconds(bytes: &[u8]) -> Vec<u8> {
        let text = String::from_utf8_lossy(bytes);
        text.lines()
            .map(|l| if l.trim_start().starts_with("\"seconds\":") { "  \"seconds\": T," } else { l })
            .collect::<Vec<_>>()
            .join("\n")
            .into_bytes()
    }

    /// A stability map (SLIP against MD-SLIP, both models' cells one batch) stopped after one
    /// chunk says so, and resumed writes the uninterrupted run's files: the chunk rows carry
    /// every cell (no-gait cells' NaN and reason, stable and unstable gaits) to the same bytes.
    #[test]
    fn a_stopped_stability_map_resumes_to_the_uninterrupted_bytes() {
        let base = std::env::temp_dir().join(format!("hoplab-run-map-{}", std::process::id()));
        let s = Scenario::parse("kind = \"stability-map\"\nmodel = \"slip\"\nversus = \"md-slip\"\ngrid = \"4x5\"\n")
            .unwrap();
        let rec = Recorder(Mutex::new(Vec::new()));
        let front = |exec: Executor<'static>| Front { output: &rec, progress: &Quiet, exec, chunk: Some(3) };
        let whole = base.join("whole");
        assert!(matches!(run(&s, "x", &whole, &front(Executor::default())).unwrap(), Outcome::Complete(_)));
        let resumed = base.join("resumed");
        let stop = Executor { stop_after_chunks: Some(1), ..Executor::default() };
        match run(&s, "x", &resumed, &front(stop)).unwrap() {
            Outcome::Partial { present, total, stop } => {
                assert_eq!((present, total, stop), (1, 14, crate::study::executor::Stop::StoppedAfterChunks(1)))
            }
            Outcome::Complete(_) => panic!("a stopped run completed"),
        }
        assert!(!resumed.join("summary.json").exists());
        let again = Executor { resume: true, ..Executor::default() };
        assert!(matches!(run(&s, "x", &resumed, &front(again)).unwrap(), Outcome::Complete(_)));
        let (a, b) = (masked_files(&whole), masked_files(&resumed));
        assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
        for (k, v) in &a {
            assert!(v == &b[k], "{k} differs");
        }
        let slip = std::str::from_utf8(&a["slip.csv"]).unwrap().to_string();
        let md = std::str::from_utf8(&a["md-slip.csv"]).unwrap().to_string();
        assert_eq!((slip.lines().count(), md.lines().count()), (21, 21));
        // MD-SLIP's cells at ydot_a = 0 have no gait (an empty control, the reason), others a
        // stable gait; SLIP has unstable gaits.
        assert!(md.contains(",,,,,,,,,,,,,false,0,\"no control") && md.contains(",true,1,\n"), "{md}");
        assert!(slip.contains(",false,1,\n"), "{slip}");
        std::fs::remove_dir_all(&base).ok();
    }

    /// Paper 1's runs are a batch of records (a unit per run: a controller, a drop on fresh
    /// ground, a hopper): stopped after one, resumed, they write the uninterrupted run's files,
    /// their series and stride tables read back from the chunks to the same bytes.
    #[test]
    fn stopped_paper1_runs_resume_to_the_uninterrupted_bytes() {
        let base = std::env::temp_dir().join(format!("hoplab-run-records-{}", std::process::id()));
        let hopper = std::fs::read_to_string(format!("{}/../../scenarios/hopper-10s.toml", env!("CARGO_MANIFEST_DIR")))
            .unwrap()
            .replace("duration = 10.0", "duration = 0.5");
        let second = hopper[hopper.find("[[hopper]]").unwrap()..].replace("thrust = 60.0", "thrust = 40.0");
        let hoppers = Scenario::parse(&format!("{hopper}\n{second}")).unwrap();
        let rec = Recorder(Mutex::new(Vec::new()));
        let front = |exec: Executor<'static>| Front { output: &rec, progress: &Quiet, exec, chunk: None };
        for (name, s, units) in [
            ("fig2", scenario("paper1-fig2.toml"), 2),
            ("fig4", scenario("paper1-fig4.toml"), 4),
            ("hoppers", hoppers, 2),
        ] {
            let whole = base.join(name).join("whole");
            assert!(matches!(run(&s, name, &whole, &front(Executor::default())).unwrap(), Outcome::Complete(_)));
            let resumed = base.join(name).join("resumed");
            let stop = Executor { stop_after_chunks: Some(1), ..Executor::default() };
            match run(&s, name, &resumed, &front(stop)).unwrap() {
                Outcome::Partial { present, total, .. } => assert_eq!((present, total), (1, units), "{name}"),
                Outcome::Complete(_) => panic!("{name}: a stopped run completed"),
            }
            let again = Executor { resume: true, ..Executor::default() };
            assert!(matches!(run(&s, name, &resumed, &front(again)).unwrap(), Outcome::Complete(_)));
            let (a, b) = (masked_files(&whole), masked_files(&resumed));
            assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>(), "{name}");
            assert!(a.len() >= 3, "{name}: {:?}", a.keys());
            for (k, v) in &a {
                assert!(v == &b[k], "{name}: {k} differs");
            }
        }
        std::fs::remove_dir_all(&base).ok();
    }

    /// A progress display that counts: what a route announces is what it then reports.
    #[derive(Default)]
    struct Count(std::sync::atomic::AtomicU64, std::sync::atomic::AtomicU64, std::sync::atomic::AtomicU64);

    impl Progress for Count {
        fn start(&self, _: &str, total: u64, _: &str) {
            self.0.fetch_add(total, std::sync::atomic::Ordering::Relaxed);
        }
        fn advance(&self, n: usize) {
            self.1.fetch_add(n as u64, std::sync::atomic::Ordering::Relaxed);
        }
        fn finish(&self) {
            self.2.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
    }

    /// A chunked study's progress ends at the total it announced (every state of the viability
    /// grid), and its display is closed once.
    #[test]
    fn progress_ends_at_its_announced_total() {
        let dir = std::env::temp_dir().join(format!("hoplab-run-progress-{}", std::process::id()));
        let rec = Recorder(Mutex::new(Vec::new()));
        let count = Count::default();
        let front = Front { output: &rec, progress: &count, exec: Executor::default(), chunk: Some(7) };
        let s = scenario("robustness-viability-slip.toml");
        assert!(matches!(run(&s, "x", &dir, &front).unwrap(), Outcome::Complete(_)));
        let [total, done, finished] =
            [&count.0, &count.1, &count.2].map(|a| a.load(std::sync::atomic::Ordering::Relaxed));
        assert!(total >= 100 && done == total && finished == 1, "{total} {done} {finished}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
