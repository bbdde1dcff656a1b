//! Long sweeps that survive: the work (a list of units, for example one model at one grid cell) is
//! cut into fixed chunks; each finished chunk is written to DIR/chunks/ under a temporary name and
//! renamed, so a file there is always complete. A run computes the chunks that are missing
//! (`--resume` after Ctrl-C or a kill continues where it stopped), optionally only those of one
//! shard (`--shard i/N`: chunks k with k mod N = i), and merges all chunks in order once every
//! one is present. The merged result is the same bytes whatever the interruptions, shards or
//! thread count, because every unit is computed independently and deterministically.
//!
//! DIR/sweep.json records the sweep's parameters; resuming or adding shards with other
//! parameters is refused.

use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use serde::{de::DeserializeOwned, Serialize};
use std::path::{Path, PathBuf};

/// A shard i of N (0 <= i < N).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

/// Parses "i/N" with 0 <= i < N (Slurm: `--shard $SLURM_ARRAY_TASK_ID/N` with `--array=0-(N-1)`).
pub fn parse_shard(s: &str) -> Result<Shard> {
    let (a, b) = s.split_once('/').with_context(|| format!("--shard {s:?}: write it as i/N, for example 0/3"))?;
    let (index, count): (usize, usize) = (
        a.trim().parse().with_context(|| format!("--shard {s:?}: {a:?} is not a whole number"))?,
        b.trim().parse().with_context(|| format!("--shard {s:?}: {b:?} is not a whole number"))?,
    );
    if count == 0 || index >= count {
        bail!("--shard {s}: need 0 <= i < N (shards are numbered from 0, as Slurm array tasks are)");
    }
    Ok(Shard { index, count })
}

/// What a sweep is and where it goes.
pub struct Spec {
    /// File-name stem of the chunks, e.g. "rough-sweep".
    pub name: &'static str,
    pub out: PathBuf,
    /// The parameters that define the result; must match to resume or merge.
    pub manifest: serde_json::Value,
    pub units: usize,
    pub chunk: usize,
    pub resume: bool,
    pub shard: Option<Shard>,
}

impl Spec {
    fn chunk_dir(&self) -> PathBuf {
        self.out.join("chunks")
    }
    fn chunk_path(&self, k: usize) -> PathBuf {
        self.chunk_dir().join(format!("{}-{k:05}.csv", self.name))
    }
    pub fn chunks(&self) -> usize {
        self.units.div_ceil(self.chunk)
    }
    /// The units of chunk k.
    fn units_of(&self, k: usize) -> std::ops::Range<usize> {
        k * self.chunk..((k + 1) * self.chunk).min(self.units)
    }
    /// This run's chunks (its shard's) that are not on disk yet.
    fn pending(&self) -> Vec<usize> {
        (0..self.chunks())
            .filter(|k| self.shard.is_none_or(|s| k % s.count == s.index))
            .filter(|&k| !self.chunk_path(k).exists())
            .collect()
    }
}

/// Outcome of a run: all rows in unit order once every chunk exists, or how many are still missing
/// (other shards' work).
#[derive(Debug)]
pub enum Outcome<R> {
    Complete(Vec<R>),
    Partial { present: usize, total: usize },
}

fn check_manifest(spec: &Spec) -> Result<()> {
    let path = spec.out.join("sweep.json");
    let text = serde_json::to_string_pretty(&spec.manifest)?;
    if path.exists() {
        let old = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        let old: serde_json::Value =
            serde_json::from_str(&old).with_context(|| format!("{} is not a sweep manifest", path.display()))?;
        if old != spec.manifest {
            bail!(
                "{} holds a different sweep ({}); use another --out, or the same parameters to resume it",
                spec.out.display(),
                old
            );
        }
        if !spec.resume && spec.shard.is_none() {
            bail!(
                "{} already holds this sweep; pass --resume to continue (or merge) it, or choose another --out",
                spec.out.display()
            );
        }
        return Ok(());
    }
    write_atomic(&path, text.as_bytes())
}

/// Writes `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|s| s.to_str()).unwrap_or("file");
    let tmp = dir.join(format!(".{name}.part-{}", std::process::id()));
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Runs the missing chunks of `spec` (of its shard) in parallel, `compute(unit)` giving each
/// unit's rows and `tick()` called once per unit, then merges if all chunks are present.
pub fn run<R, F>(spec: &Spec, compute: F, tick: &(dyn Fn() + Sync)) -> Result<Outcome<R>>
where
    R: Serialize + DeserializeOwned + Send,
    F: Fn(usize) -> Vec<R> + Sync,
{
    if spec.chunk == 0 {
        bail!("chunk size must be at least 1");
    }
    std::fs::create_dir_all(spec.chunk_dir()).with_context(|| format!("creating {}", spec.chunk_dir().display()))?;
    check_manifest(spec)?;
    // Left-over temporary files of a killed run are never read; remove them.
    for e in std::fs::read_dir(spec.chunk_dir())?.flatten() {
        if e.file_name().to_string_lossy().starts_with('.') {
            let _ = std::fs::remove_file(e.path());
        }
    }
    // Test hook: HOPLAB_STOP_AFTER_CHUNKS=K writes only K of the pending chunks and stops, as a
    // kill after K chunks would, so that interruption tests do not depend on timing.
    let stop_after = std::env::var("HOPLAB_STOP_AFTER_CHUNKS").ok().and_then(|v| v.parse::<usize>().ok());
    let started = std::sync::atomic::AtomicUsize::new(0);
    spec.pending().par_iter().try_for_each(|&k| -> Result<()> {
        if stop_after.is_some_and(|n| started.fetch_add(1, std::sync::atomic::Ordering::Relaxed) >= n) {
            return Ok(());
        }
        let mut w = csv::Writer::from_writer(Vec::new());
        for u in spec.units_of(k) {
            for row in compute(u) {
                w.serialize(row)?;
            }
            tick();
        }
        let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
        write_atomic(&spec.chunk_path(k), &bytes)
    })?;
    let present = (0..spec.chunks()).filter(|&k| spec.chunk_path(k).exists()).count();
    if present < spec.chunks() {
        return Ok(Outcome::Partial { present, total: spec.chunks() });
    }
    let mut rows = Vec::new();
    for k in 0..spec.chunks() {
        let path = spec.chunk_path(k);
        let mut r = csv::Reader::from_path(&path).with_context(|| format!("reading {}", path.display()))?;
        for row in r.deserialize() {
            rows.push(row.with_context(|| format!("reading {}", path.display()))?);
        }
    }
    Ok(Outcome::Complete(rows))
}

/// The note of a shard that finished its own chunks while others are still missing.
pub fn partial_note(spec: &Spec, seconds: f64, present: usize, total: usize) {
    errln!(
        "shard done in {seconds:.1} s: {present} of {total} chunks present in {}; when all shards have finished, run the same command with --resume and without --shard there to merge",
        spec.out.display()
    );
}

/// With `--json`, an unfinished sweep (a shard done, others missing) prints this object.
pub fn partial_json(out: &Path) -> Result<()> {
    let note = "some chunks are missing: when all shards have finished, run the same command with --resume";
    outln!("{}", serde_json::to_string_pretty(&serde_json::json!({ "complete": false, "out": out, "note": note }))?);
    Ok(())
}

/// Units (not chunks) a run will compute: for the progress bar.
pub fn pending_units(spec: &Spec) -> usize {
    spec.pending().into_iter().map(|k| spec.units_of(k).len()).sum()
}

/// `run` over `units` with a progress bar (ETA) on stderr and the thread count of `threads`.
pub fn run_with_progress<R, F>(spec: &Spec, threads: Option<usize>, label: &str, compute: F) -> Result<Outcome<R>>
where
    R: Serialize + DeserializeOwned + Send,
    F: Fn(usize) -> Vec<R> + Sync + Send,
{
    let bar = crate::output::progress_bar(pending_units(spec) as u64, label.to_string(), "initial conditions");
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build()?;
    let out = pool.install(|| run(spec, compute, &|| bar.inc(1)));
    bar.finish_and_clear();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_from_zero() {
        assert_eq!(parse_shard("2/3").unwrap(), Shard { index: 2, count: 3 });
        assert!(parse_shard("3/3").is_err());
        assert!(parse_shard("1-3").is_err());
        assert!(parse_shard("0/0").is_err());
    }

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Row {
        unit: usize,
        value: f64,
        note: Option<String>,
    }

    fn spec(dir: &Path, resume: bool, shard: Option<Shard>) -> Spec {
        Spec {
            name: "t",
            out: dir.to_path_buf(),
            manifest: serde_json::json!({"n": 23}),
            units: 23,
            chunk: 4,
            resume,
            shard,
        }
    }

    fn compute(u: usize) -> Vec<Row> {
        vec![Row { unit: u, value: (u as f64).sqrt() / 3.0, note: u.is_multiple_of(2).then(|| "even".into()) }]
    }

    #[test]
    fn shards_resume_and_merge_to_the_same_rows() {
        let base = std::env::temp_dir().join(format!("hoplab-store-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let one = base.join("one");
        let Outcome::Complete(all) = run(&spec(&one, false, None), compute, &|| {}).unwrap() else { panic!() };
        assert_eq!(all.len(), 23);
        assert_eq!(all[7], compute(7).remove(0));
        // A second plain run into the same folder is refused; --resume merges without work.
        assert!(run::<Row, _>(&spec(&one, false, None), compute, &|| {}).is_err());
        let Outcome::Complete(again) =
            run::<Row, _>(&spec(&one, true, None), |_| panic!("no work left"), &|| {}).unwrap()
        else {
            panic!()
        };
        assert_eq!(again, all);
        // Three shards, then a merge.
        let sharded = base.join("sharded");
        for i in 0..3 {
            let s = Some(Shard { index: i, count: 3 });
            let out = run(&spec(&sharded, false, s), compute, &|| {}).unwrap();
            assert_eq!(matches!(out, Outcome::Complete(_)), i == 2);
        }
        let Outcome::Complete(merged) = run(&spec(&sharded, true, None), compute, &|| {}).unwrap() else { panic!() };
        assert_eq!(merged, all);
        // An interrupted run: chunks missing and a stale temporary file.
        std::fs::remove_file(spec(&sharded, true, None).chunk_path(2)).unwrap();
        std::fs::write(sharded.join("chunks").join(".t-00003.csv.part-1"), "garbage").unwrap();
        let Outcome::Complete(resumed) = run(&spec(&sharded, true, None), compute, &|| {}).unwrap() else { panic!() };
        assert_eq!(resumed, all);
        // Other parameters are refused.
        let mut other = spec(&sharded, true, None);
        other.manifest = serde_json::json!({"n": 24});
        assert!(run::<Row, _>(&other, compute, &|| {}).unwrap_err().to_string().contains("different sweep"));
        let _ = std::fs::remove_dir_all(&base);
    }
}
