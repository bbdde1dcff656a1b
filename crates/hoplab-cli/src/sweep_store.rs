//! The CLI's side of the library's executor (`hoplab::study::executor`): a folder store under
//! `--out`, the flags `--resume`, `--shard i/N`, `--chunk`, `--threads`, and a progress bar.
//! A finished chunk is written under a temporary name and renamed, so `--resume` after Ctrl-C or
//! a kill continues where it stopped; shards merge with `--resume` once all have run
//! ([docs/sweeps.md](../../../docs/sweeps.md)).

use anyhow::Result;
use hoplab::study::{DirStore, Executor, Outcome, Shard, StudyError};
use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};

/// `--shard i/N`.
pub fn parse_shard(s: &str) -> Result<Shard> {
    s.parse::<Shard>().map_err(|e| anyhow::anyhow!("--{e}"))
}

/// Writes `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(hoplab::study::executor::write_atomic(path, bytes)?)
}

/// Where a batch goes and how it runs (the executor's flags).
pub struct Run<'a> {
    pub name: &'a str,
    pub out: &'a Path,
    pub resume: bool,
    pub shard: Option<Shard>,
    pub threads: Option<usize>,
}

impl Run<'_> {
    /// Runs `study` on an executor with a progress bar over its `units` (cut into `chunk`s);
    /// `None` (after a note on stderr) when this shard is done but others are missing.
    pub fn study<T>(
        &self,
        units: usize,
        chunk: usize,
        study: impl FnOnce(&Executor, &DirStore) -> Result<Outcome<T>, StudyError>,
    ) -> Result<Option<T>> {
        if self.threads == Some(0) {
            anyhow::bail!("--threads 0: give at least one thread");
        }
        let store = DirStore::new(self.out, self.name);
        let stop_after_chunks = std::env::var("HOPLAB_STOP_AFTER_CHUNKS").ok().and_then(|v| v.parse::<usize>().ok());
        let sizing = Executor { chunk: chunk.max(1), shard: self.shard, ..Default::default() };
        let bar = crate::output::progress_bar(
            sizing.pending_units(&store, units) as u64,
            self.name.to_string(),
            "initial conditions",
        );
        let tick = |n: usize| bar.inc(n as u64);
        let exec = Executor {
            chunk: chunk.max(1),
            shard: self.shard,
            resume: self.resume,
            threads: self.threads,
            progress: Some(&tick),
            cancel: None,
            stop_after_chunks,
        };
        let t0 = std::time::Instant::now();
        let out = study(&exec, &store);
        bar.finish_and_clear();
        match out? {
            Outcome::Complete(t) => Ok(Some(t)),
            Outcome::Partial { present, total } => {
                errln!(
                    "shard done in {:.1} s: {present} of {total} chunks present in {}; when all shards have finished, run the same command with --resume and without --shard there to merge",
                    t0.elapsed().as_secs_f64(),
                    self.out.display()
                );
                Ok(None)
            }
        }
    }

    /// A batch of `units` rows by `compute(unit)` with the manifest `manifest`.
    pub fn units<R, F>(
        &self,
        manifest: &serde_json::Value,
        units: usize,
        chunk: usize,
        compute: F,
    ) -> Result<Option<Vec<R>>>
    where
        R: Serialize + DeserializeOwned + Send,
        F: Fn(usize) -> Vec<R> + Sync + Send,
    {
        if chunk == 0 {
            anyhow::bail!("--chunk 0: give at least one unit per chunk");
        }
        self.study(units, chunk, |exec, store| exec.run(store, manifest, units, compute))
    }
    /// As [`Run::units`], one `compute` call per chunk of units (a lane batch over them).
    pub fn blocks<R, F>(
        &self,
        manifest: &serde_json::Value,
        units: usize,
        chunk: usize,
        compute: F,
    ) -> Result<Option<Vec<R>>>
    where
        R: Serialize + DeserializeOwned + Send,
        F: Fn(std::ops::Range<usize>, &dyn Fn(usize)) -> Vec<R> + Sync + Send,
    {
        if chunk == 0 {
            anyhow::bail!("--chunk 0: give at least one unit per chunk");
        }
        self.study(units, chunk, |exec, store| exec.run_blocks(store, manifest, units, compute))
    }
}

/// With `--json`, an unfinished sweep (a shard done, others missing) prints this object.
pub fn partial_json(out: &Path) -> Result<()> {
    let note = "some chunks are missing: when all shards have finished, run the same command with --resume";
    outln!("{}", serde_json::to_string_pretty(&serde_json::json!({ "complete": false, "out": out, "note": note }))?);
    Ok(())
}

/// The lanes this process integrated its stances in, and their utilisation (docs/lanes.md).
pub fn lane_report() -> String {
    let mode = hoplab::hybrid::lanes::LaneMode::current();
    let (useful, offered) = hoplab::hybrid::lanes::process_lane_steps();
    match mode {
        hoplab::hybrid::lanes::LaneMode::Scalar => "stances one at a time (HOPLAB_LANES=scalar)".into(),
        _ if offered == 0 => format!("lanes: {}", mode.name()),
        _ => format!("lanes: {}, {:.1} % of lane-steps useful", mode.name(), 100.0 * useful as f64 / offered as f64),
    }
}

/// The files a study wrote, printed one per line.
pub fn print_files(files: &[PathBuf]) {
    for p in files {
        outln!("  {}", p.display());
    }
}
