//! The CLI's side of the library's executor (`hoplab::study::executor`): a folder store under
//! `--out`, the flags `--resume`, `--shard i/N`, `--chunk`, `--threads`, and a progress bar.
//! A finished chunk is written under a temporary name and renamed, so `--resume` after Ctrl-C or
//! a kill continues where it stopped; shards merge with `--resume` once all have run
//! ([docs/sweeps.md](../../../docs/sweeps.md)).

use anyhow::Result;
use hoplab::report::run::{Front, Ran};
use hoplab::study::executor::Stop;
use hoplab::study::{Executor, Outcome, Shard};
use std::path::Path;

/// Writes `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(hoplab::study::executor::write_atomic(path, bytes)?)
}

/// Where a batch goes and how it runs (the executor's flags).
pub struct Run<'a> {
    pub out: &'a Path,
    pub resume: bool,
    pub shard: Option<Shard>,
    pub threads: Option<usize>,
}

impl<'a> Run<'a> {
    /// The flags `--out`, `--resume`, `--shard i/N` and `--threads` of a chunked study.
    pub fn flags(out: &'a Path, resume: bool, shard: Option<&str>, threads: Option<usize>) -> Result<Self> {
        let shard = shard.map(|s| s.parse::<Shard>().map_err(|e| anyhow::anyhow!("--{e}"))).transpose()?;
        Ok(Run { out, resume, shard, threads })
    }

    /// Runs a library study into `out` through the one route (`hoplab::report::run`) on an
    /// executor with these flags, a progress bar and the CLI's writer, and prints its report
    /// (with `--json`, its summary); a shard whose siblings are missing notes it on stderr.
    /// `chunk`: the `--chunk` flag of studies whose config does not hold it.
    pub fn report(
        &self,
        chunk: Option<usize>,
        json: bool,
        study: impl FnOnce(&Front) -> Result<Outcome<Ran>>,
    ) -> Result<()> {
        if self.threads == Some(0) {
            anyhow::bail!("--threads 0: give at least one thread");
        }
        if chunk == Some(0) {
            anyhow::bail!("--chunk 0: give at least one unit per chunk");
        }
        let stop_after_chunks = std::env::var("HOPLAB_STOP_AFTER_CHUNKS").ok().and_then(|v| v.parse::<usize>().ok());
        let bar = crate::output::Bar::default();
        let exec = Executor {
            shard: self.shard,
            resume: self.resume,
            threads: self.threads,
            stop_after_chunks,
            ..Default::default()
        };
        let front = Front { output: &crate::table::Files, progress: &bar, exec, chunk };
        let t0 = std::time::Instant::now();
        match study(&front)? {
            Outcome::Complete(r) if json => outln!("{}", r.summary),
            Outcome::Complete(r) => crate::emit(r.text.trim_end_matches('\n')),
            Outcome::Partial { present, total, stop } => {
                let next = match stop {
                    Stop::ShardDone => "when all shards have finished, run the same command with --resume and without --shard there to merge",
                    Stop::Cancelled | Stop::StoppedAfterChunks(_) => "run the same command with --resume to continue",
                };
                errln!(
                    "{stop} in {:.1} s: {present} of {total} chunks present in {}; {next}",
                    t0.elapsed().as_secs_f64(),
                    self.out.display()
                );
                if json {
                    partial_json(self.out, stop)?;
                }
            }
        }
        Ok(())
    }
}

/// With `--json`, an unfinished sweep (a shard done, others missing) prints this object.
pub fn partial_json(out: &Path, stop: Stop) -> Result<()> {
    let note = "some chunks are missing: when all shards have finished, run the same command with --resume";
    let json = serde_json::json!({ "complete": false, "out": out, "note": note, "stop": stop });
    outln!("{}", serde_json::to_string_pretty(&json)?);
    Ok(())
}
