//! One executor for every batch of independent units (one model at one grid cell, one state of
//! a viability grid, ...): the units are cut into fixed chunks; the chunks a run still needs are
//! computed in parallel and handed to a [`ChunkStore`]; once every chunk is present they are
//! merged in order. Every unit is computed independently and deterministically, so the merged
//! rows are the same bytes whatever the thread count, shards, interruptions or store.
//!
//! Shards (`Shard { index: i, count: N }`: chunks k with k mod N = i) let N processes, a Slurm
//! array or a Dask cluster share one batch; a run that stops early (cancelled, or a test's
//! `stop_after_chunks`) keeps the chunks it finished, and the next run computes only the rest.

use crate::params::ParamError;
use serde::{de::DeserializeOwned, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

/// What can go wrong in a study besides a bad parameter: the store, and files.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error(transparent)]
    Param(#[from] ParamError),
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// The store refused the batch (another sweep in the folder, a corrupt chunk, ...).
    #[error("{0}")]
    Store(String),
    /// A finished study's files could not be written (a figure, a table).
    #[error("writing the files: {0}")]
    Write(String),
    /// A unit of work failed (the study's own error, e.g. an MFPT chain without a solution).
    #[error(transparent)]
    Unit(Box<dyn std::error::Error + Send + Sync>),
}

impl StudyError {
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        StudyError::Io { path: path.to_path_buf(), source }
    }
}

/// A shard i of N (0 <= i < N).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = ParamError;
    /// "i/N" with 0 <= i < N (Slurm: `--shard $SLURM_ARRAY_TASK_ID/N` with `--array=0-(N-1)`).
    fn from_str(s: &str) -> Result<Self, ParamError> {
        let bad = |why: String| ParamError::choice("shard", format!("{s:?}: {why}"));
        let (a, b) = s.split_once('/').ok_or_else(|| bad("write it as i/N, for example 0/3".into()))?;
        let num = |t: &str| t.trim().parse::<usize>().map_err(|_| bad(format!("{t:?} is not a whole number")));
        let (index, count) = (num(a)?, num(b)?);
        if count == 0 || index >= count {
            return Err(bad("need 0 <= i < N (shards are numbered from 0, as Slurm array tasks are)".into()));
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Where finished chunks live. Chunks are CSV bytes of their units' rows, keyed by chunk index.
pub trait ChunkStore: Sync {
    /// Called once before a run with the batch's manifest (the parameters that define the
    /// result): a store that already holds another batch refuses; one that holds this batch
    /// refuses unless the run resumes or is a shard.
    fn open(&self, manifest: &serde_json::Value, resume: bool, sharded: bool) -> Result<(), StudyError>;
    fn contains(&self, chunk: usize) -> bool;
    fn put(&self, chunk: usize, bytes: Vec<u8>) -> Result<(), StudyError>;
    fn get(&self, chunk: usize) -> Result<Vec<u8>, StudyError>;
    /// A finished piece of work beside the chunks (an ensemble member), kept under `name`.
    fn put_record(&self, name: &str, bytes: &[u8]) -> Result<(), StudyError>;
    fn record(&self, name: &str) -> Option<Vec<u8>>;
}

/// Writes `path` through a temporary file in the same folder and a rename, so that a file under
/// its final name is always complete.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StudyError> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let name = path.file_name().and_then(|s| s.to_str()).unwrap_or("file");
    let tmp = dir.join(format!(".{name}.part-{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| StudyError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| StudyError::io(path, e))
}

/// Chunks as files: DIR/chunks/NAME-00000.csv (`.toml` for a batch of records), ..., and the
/// manifest in DIR/sweep.json.
#[derive(Debug, Clone)]
pub struct DirStore {
    pub out: PathBuf,
    pub name: String,
    /// The chunk files' extension: "csv" (rows), "toml" (records, `Executor::run_records`).
    pub ext: &'static str,
}

impl DirStore {
    pub fn new(out: impl Into<PathBuf>, name: impl Into<String>) -> Self {
        Self { out: out.into(), name: name.into(), ext: "csv" }
    }
    /// A store of records (`Executor::run_records`): chunk files NAME-00000.toml.
    pub fn records(self) -> Self {
        Self { ext: "toml", ..self }
    }
    fn chunk_dir(&self) -> PathBuf {
        self.out.join("chunks")
    }
    fn chunk_path(&self, k: usize) -> PathBuf {
        self.chunk_dir().join(format!("{}-{k:05}.{}", self.name, self.ext))
    }
}

impl ChunkStore for DirStore {
    fn open(&self, manifest: &serde_json::Value, resume: bool, sharded: bool) -> Result<(), StudyError> {
        let dir = self.chunk_dir();
        std::fs::create_dir_all(&dir).map_err(|e| StudyError::io(&dir, e))?;
        // Left-over temporary files of a killed run are never read; remove them.
        for e in std::fs::read_dir(&dir).map_err(|e| StudyError::io(&dir, e))?.flatten() {
            if e.file_name().to_string_lossy().starts_with('.') {
                let _ = std::fs::remove_file(e.path());
            }
        }
        let path = self.out.join("sweep.json");
        if path.exists() {
            let old = std::fs::read_to_string(&path).map_err(|e| StudyError::io(&path, e))?;
            let old: serde_json::Value = serde_json::from_str(&old)
                .map_err(|_| StudyError::Store(format!("{} is not a sweep manifest", path.display())))?;
            if &old != manifest {
                return Err(StudyError::Store(format!(
                    "{} holds a different sweep ({old}); use another output folder, or the same parameters to resume it",
                    self.out.display()
                )));
            }
            if !resume && !sharded {
                return Err(StudyError::Store(format!(
                    "{} already holds this sweep; resume it (--resume, resume=True) to continue or merge it, or choose another output folder",
                    self.out.display()
                )));
            }
            return Ok(());
        }
        let text = serde_json::to_string_pretty(manifest).map_err(|e| StudyError::Store(e.to_string()))?;
        write_atomic(&path, text.as_bytes())
    }
    fn contains(&self, k: usize) -> bool {
        self.chunk_path(k).exists()
    }
    fn put(&self, k: usize, bytes: Vec<u8>) -> Result<(), StudyError> {
        write_atomic(&self.chunk_path(k), &bytes)
    }
    fn get(&self, k: usize) -> Result<Vec<u8>, StudyError> {
        let path = self.chunk_path(k);
        std::fs::read(&path).map_err(|e| StudyError::io(&path, e))
    }
    fn put_record(&self, name: &str, bytes: &[u8]) -> Result<(), StudyError> {
        let path = self.out.join(name);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| StudyError::io(dir, e))?;
        }
        write_atomic(&path, bytes)
    }
    fn record(&self, name: &str) -> Option<Vec<u8>> {
        std::fs::read(self.out.join(name)).ok()
    }
}

/// Chunks in memory: the in-process default, and the way shards computed elsewhere (another
/// process, a Dask worker) come back to be merged.
#[derive(Debug, Default)]
pub struct MemoryStore {
    chunks: Mutex<BTreeMap<usize, Vec<u8>>>,
    records: Mutex<BTreeMap<String, Vec<u8>>>,
}

impl MemoryStore {
    pub fn new() -> Self {
        Self::default()
    }
    /// A store holding chunks computed elsewhere.
    pub fn with_chunks(chunks: BTreeMap<usize, Vec<u8>>) -> Self {
        Self { chunks: Mutex::new(chunks), records: Mutex::default() }
    }
    pub fn into_chunks(self) -> BTreeMap<usize, Vec<u8>> {
        self.chunks.into_inner().unwrap_or_else(|p| p.into_inner())
    }
    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<usize, Vec<u8>>> {
        self.chunks.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl ChunkStore for MemoryStore {
    fn open(&self, _: &serde_json::Value, _: bool, _: bool) -> Result<(), StudyError> {
        Ok(())
    }
    fn contains(&self, k: usize) -> bool {
        self.lock().contains_key(&k)
    }
    fn put(&self, k: usize, bytes: Vec<u8>) -> Result<(), StudyError> {
        self.lock().insert(k, bytes);
        Ok(())
    }
    fn get(&self, k: usize) -> Result<Vec<u8>, StudyError> {
        self.lock().get(&k).cloned().ok_or_else(|| StudyError::Store(format!("chunk {k} is missing")))
    }
    fn put_record(&self, name: &str, bytes: &[u8]) -> Result<(), StudyError> {
        self.records.lock().unwrap_or_else(|p| p.into_inner()).insert(name.into(), bytes.to_vec());
        Ok(())
    }
    fn record(&self, name: &str) -> Option<Vec<u8>> {
        self.records.lock().unwrap_or_else(|p| p.into_inner()).get(name).cloned()
    }
}

/// What a long run reports as it goes (the CLI draws a progress bar; Python calls back, or
/// nothing). Called from the worker threads.
pub trait Progress: Sync {
    /// A run of `total` units named `what` starts.
    fn start(&self, _what: &str, _total: u64, _unit: &str) {}
    /// `n` more units finished.
    fn advance(&self, _n: usize) {}
    /// What runs now (a study's stage: "sigma 0.04, deadbeat: Monte Carlo").
    fn message(&self, _what: &str) {}
    /// The run ended.
    fn finish(&self) {}
}

/// No progress shown.
pub struct Quiet;

impl Progress for Quiet {}

/// A run's result: complete once every chunk exists (the executor's rows in unit order, a
/// study's report), or how many chunks are present and why the run stopped short.
#[derive(Debug)]
pub enum Outcome<T> {
    Complete(T),
    Partial { present: usize, total: usize, stop: Stop },
}

/// Why a run stopped before every chunk was present (its finished chunks are kept: a run
/// with `resume` continues).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stop {
    /// This shard's chunks are done; other shards' are missing.
    ShardDone,
    /// The executor's `cancel` flag was set.
    Cancelled,
    /// The executor's `stop_after_chunks` was reached (as a kill after them would stop it).
    StoppedAfterChunks(usize),
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stop::ShardDone => f.write_str("shard done"),
            Stop::Cancelled => f.write_str("cancelled"),
            Stop::StoppedAfterChunks(n) => write!(f, "stopped after {n} chunks"),
        }
    }
}

/// How a batch runs: chunk size, shard, resume, threads, progress and cancellation. None of it
/// changes the rows.
#[derive(Clone, Copy)]
pub struct Executor<'a> {
    /// Units per chunk (at least 1).
    pub chunk: usize,
    pub shard: Option<Shard>,
    /// Continue (or merge) a batch already in the store.
    pub resume: bool,
    /// Worker threads; `None` is every core.
    pub threads: Option<usize>,
    /// Called with 1 for every finished unit, from the worker threads.
    pub progress: Option<&'a (dyn Fn(usize) + Sync)>,
    /// Set from outside to stop: no new chunk starts, finished ones are kept.
    pub cancel: Option<&'a AtomicBool>,
    /// Compute at most this many chunks and stop, as a kill after them would (tests of resume).
    pub stop_after_chunks: Option<usize>,
}

impl Default for Executor<'_> {
    fn default() -> Self {
        Self {
            chunk: 50,
            shard: None,
            resume: false,
            threads: None,
            progress: None,
            cancel: None,
            stop_after_chunks: None,
        }
    }
}

impl<'a> Executor<'a> {
    pub fn chunks(&self, units: usize) -> usize {
        units.div_ceil(self.chunk.max(1))
    }
    fn units_of(&self, k: usize, units: usize) -> std::ops::Range<usize> {
        k * self.chunk..((k + 1) * self.chunk).min(units)
    }
    /// This run's chunks (its shard's) that are not in the store yet.
    pub fn pending(&self, store: &dyn ChunkStore, units: usize) -> Vec<usize> {
        (0..self.chunks(units))
            .filter(|k| self.shard.is_none_or(|s| k % s.count == s.index))
            .filter(|&k| !store.contains(k))
            .collect()
    }
    /// Units (not chunks) this run will compute: for a progress bar's length.
    pub fn pending_units(&self, store: &dyn ChunkStore, units: usize) -> usize {
        self.pending(store, units).into_iter().map(|k| self.units_of(k, units).len()).sum()
    }

    /// Runs `f` on this executor's thread pool (every nested rayon call included).
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> Result<T, StudyError> {
        match self.threads {
            None => Ok(f()),
            Some(n) => {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| StudyError::Store(format!("threads = {n}: {e}")))?;
                Ok(pool.install(f))
            }
        }
    }

    /// A batch kept in memory (no store, no shards): `compute(unit)` for every unit in parallel,
    /// `progress(1)` after each, the results in unit order whatever the thread count; the first
    /// error (in unit order) wins. A cancelled batch stops starting units and is `Ok(None)`.
    pub fn map<R, E, F>(&self, units: usize, compute: F) -> Result<Option<Vec<R>>, E>
    where
        R: Send,
        E: Send + From<StudyError>,
        F: Fn(usize) -> Result<R, E> + Sync + Send,
    {
        use rayon::prelude::*;
        let cancelled = || self.cancel.is_some_and(|c| c.load(Ordering::Relaxed));
        let out: Vec<Option<Result<R, E>>> = self.install(|| {
            (0..units)
                .into_par_iter()
                .map(|u| {
                    if cancelled() {
                        return None;
                    }
                    let r = compute(u);
                    if let Some(p) = self.progress {
                        p(1);
                    }
                    Some(r)
                })
                .collect()
        })?;
        if out.iter().any(Option::is_none) {
            return Ok(None);
        }
        out.into_iter().flatten().collect::<Result<Vec<R>, E>>().map(Some)
    }

    /// Computes the missing chunks of a batch of `units` (of this shard), `compute(unit)` giving
    /// each unit's rows, puts them into `store`, and merges all chunks once every one is present.
    pub fn run<R, F>(
        &self,
        store: &dyn ChunkStore,
        manifest: &serde_json::Value,
        units: usize,
        compute: F,
    ) -> Result<Outcome<Vec<R>>, StudyError>
    where
        R: Serialize + DeserializeOwned + Send,
        F: Fn(usize) -> Vec<R> + Sync + Send,
    {
        self.unit_by_unit(store, manifest, units, |u| Ok::<_, StudyError>(compute(u)), Encoding::Rows)
    }

    /// [`Executor::run`] for units whose results are whole records (a run's series, its stride
    /// table, its page's view) and that can fail (the first error stops new chunks; finished ones
    /// stay): a chunk holds them as TOML (`[[records]]`), which prints
    /// every number so that it parses back to the same bits, NaN and infinities included.
    pub fn run_records<R, E, F>(
        &self,
        store: &dyn ChunkStore,
        manifest: &serde_json::Value,
        units: usize,
        compute: F,
    ) -> Result<Outcome<Vec<R>>, E>
    where
        R: Serialize + DeserializeOwned + Send,
        E: From<StudyError> + Send,
        F: Fn(usize) -> Result<Vec<R>, E> + Sync + Send,
    {
        self.unit_by_unit(store, manifest, units, compute, Encoding::Records)
    }

    /// A batch whose chunks compute their units one by one, in unit order.
    fn unit_by_unit<R, E, F>(
        &self,
        store: &dyn ChunkStore,
        manifest: &serde_json::Value,
        units: usize,
        compute: F,
        encoding: Encoding,
    ) -> Result<Outcome<Vec<R>>, E>
    where
        R: Serialize + DeserializeOwned + Send,
        E: From<StudyError> + Send,
        F: Fn(usize) -> Result<Vec<R>, E> + Sync + Send,
    {
        let rows = |range: std::ops::Range<usize>, progress: &dyn Fn(usize)| {
            let mut rows = Vec::new();
            for u in range {
                rows.extend(compute(u)?);
                progress(1);
            }
            Ok(rows)
        };
        self.batch(store, manifest, units, rows, encoding)
    }

    /// [`Executor::run`] with one call per chunk: `compute(units, progress)` gives the rows of a
    /// chunk's units in unit order (a lane batch over them, `hybrid::lanes`) and reports finished
    /// units through `progress`.
    pub fn run_blocks<R, F>(
        &self,
        store: &dyn ChunkStore,
        manifest: &serde_json::Value,
        units: usize,
        compute: F,
    ) -> Result<Outcome<Vec<R>>, StudyError>
    where
        R: Serialize + DeserializeOwned + Send,
        F: Fn(std::ops::Range<usize>, &dyn Fn(usize)) -> Vec<R> + Sync + Send,
    {
        self.batch(
            store,
            manifest,
            units,
            |r: std::ops::Range<usize>, p: &dyn Fn(usize)| Ok(compute(r, p)),
            Encoding::Rows,
        )
    }

    fn batch<R, E, F>(
        &self,
        store: &dyn ChunkStore,
        manifest: &serde_json::Value,
        units: usize,
        compute: F,
        encoding: Encoding,
    ) -> Result<Outcome<Vec<R>>, E>
    where
        R: Serialize + DeserializeOwned + Send,
        E: From<StudyError> + Send,
        F: Fn(std::ops::Range<usize>, &dyn Fn(usize)) -> Result<Vec<R>, E> + Sync + Send,
    {
        use rayon::prelude::*;
        if self.chunk == 0 {
            return Err(StudyError::from(ParamError::new("chunk", 0.0, "give at least one unit per chunk")).into());
        }
        if self.threads == Some(0) {
            return Err(StudyError::from(ParamError::new("threads", 0.0, "give at least one thread")).into());
        }
        store.open(manifest, self.resume, self.shard.is_some())?;
        let started = AtomicUsize::new(0);
        let pending = self.pending(store, units);
        let progress = |n: usize| {
            if let Some(p) = self.progress {
                p(n);
            }
        };
        self.install(|| {
            pending.par_iter().try_for_each(|&k| -> Result<(), E> {
                if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
                    || self.stop_after_chunks.is_some_and(|n| started.fetch_add(1, Ordering::Relaxed) >= n)
                {
                    return Ok(());
                }
                let rows = compute(self.units_of(k, units), &progress)?; // try_for_each: no new chunk after an error
                let bytes = encoding.encode(k, rows)?;
                Ok(store.put(k, bytes)?)
            })
        })??;
        let total = self.chunks(units);
        let present = (0..total).filter(|&k| store.contains(k)).count();
        if present < total {
            let stop = if self.cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
                Stop::Cancelled
            } else if let Some(n) = self.stop_after_chunks.filter(|&n| started.load(Ordering::Relaxed) > n) {
                Stop::StoppedAfterChunks(n)
            } else {
                Stop::ShardDone
            };
            return Ok(Outcome::Partial { present, total, stop });
        }
        let mut rows = Vec::with_capacity(units);
        for k in 0..total {
            let bytes = store.get(k)?;
            rows.extend(encoding.decode(k, &bytes)?);
        }
        Ok(Outcome::Complete(rows))
    }
}

/// How a chunk holds its units' results: flat rows as CSV, or whole records as TOML.
#[derive(Debug, Clone, Copy)]
enum Encoding {
    Rows,
    Records,
}

/// A chunk of records: `[[records]]` tables.
#[derive(Serialize, serde::Deserialize)]
struct Records<R> {
    records: Vec<R>,
}

impl Encoding {
    /// Chunk `k`'s bytes.
    fn encode<R: Serialize>(self, k: usize, rows: Vec<R>) -> Result<Vec<u8>, StudyError> {
        let bad = |e: &dyn std::fmt::Display| StudyError::Store(format!("chunk {k}: {e}"));
        match self {
            Encoding::Rows => {
                let mut w = csv::Writer::from_writer(Vec::new());
                for row in rows {
                    w.serialize(row).map_err(|e| bad(&e))?;
                }
                w.into_inner().map_err(|e| bad(&e))
            }
            Encoding::Records => {
                toml::to_string(&Records { records: rows }).map(String::into_bytes).map_err(|e| bad(&e))
            }
        }
    }
    /// Chunk `k`'s rows back.
    fn decode<R: DeserializeOwned>(self, k: usize, bytes: &[u8]) -> Result<Vec<R>, StudyError> {
        let bad = |e: &dyn std::fmt::Display| {
            StudyError::Store(format!("chunk {k} is not readable ({e}); delete it and resume"))
        };
        match self {
            Encoding::Rows => {
                csv::Reader::from_reader(bytes).deserialize().collect::<Result<_, _>>().map_err(|e| bad(&e))
            }
            Encoding::Records => {
                let text = std::str::from_utf8(bytes).map_err(|e| bad(&e))?;
                toml::from_str::<Records<R>>(text).map(|r| r.records).map_err(|e| bad(&e))
            }
        }
    }
}

/// The executor runs the library's parallel loops (`crate::parallel`): on its thread count (a
/// pool of its own when `threads` is set, else the current rayon pool), the results in unit
/// order. Progress and cancellation stay with the batch that called the loop.
impl crate::parallel::Parallel for Executor<'_> {
    fn map_units<R: Send, F: Fn(usize) -> R + Sync + Send>(&self, n: usize, f: F) -> Vec<R> {
        use rayon::prelude::*;
        let run = || (0..n).into_par_iter().map(&f).collect::<Vec<R>>();
        match self.threads {
            None => run(),
            Some(k) => match rayon::ThreadPoolBuilder::new().num_threads(k).build() {
                Ok(pool) => pool.install(run),
                // A pool that cannot start (no threads to be had): the same results on the
                // current pool.
                Err(_) => run(),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_parse_from_zero() {
        assert_eq!("2/3".parse::<Shard>().unwrap(), Shard { index: 2, count: 3 });
        assert!("3/3".parse::<Shard>().unwrap_err().to_string().contains("0 <= i < N"));
        assert!("1-3".parse::<Shard>().is_err());
        assert!("0/0".parse::<Shard>().is_err());
    }

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Row {
        unit: usize,
        value: f64,
        note: Option<String>,
    }

    fn compute(u: usize) -> Vec<Row> {
        vec![Row { unit: u, value: (u as f64).sqrt() / 3.0, note: u.is_multiple_of(2).then(|| "even".into()) }]
    }

    fn ex(resume: bool, shard: Option<Shard>) -> Executor<'static> {
        Executor { chunk: 4, resume, shard, ..Default::default() }
    }

    fn complete<R>(o: Outcome<R>) -> R {
        match o {
            Outcome::Complete(r) => r,
            Outcome::Partial { present, total, stop } => panic!("partial ({stop}): {present} of {total}"),
        }
    }

    /// The in-memory batch: unit order for any thread count, the first error in unit order,
    /// cancellation.
    #[test]
    fn in_memory_batches_keep_unit_order_and_the_first_error() {
        let square = |u: usize| -> Result<usize, StudyError> { Ok(u * u) };
        let want: Vec<usize> = (0..100).map(|u| u * u).collect();
        for threads in [Some(1), Some(2), None] {
            let e = Executor { threads, ..Default::default() };
            assert_eq!(e.map(100, square).unwrap(), Some(want.clone()));
        }
        let failing = |u: usize| if u % 7 == 3 { Err(StudyError::Store(format!("unit {u}"))) } else { Ok(u) };
        assert_eq!(Executor::default().map(50, failing).unwrap_err().to_string(), "unit 3");
        let flag = AtomicBool::new(true);
        assert_eq!(Executor { cancel: Some(&flag), ..Default::default() }.map(10, square).unwrap(), None);
    }

    /// The library's parallel loops (`crate::parallel`) give the serial results in unit order
    /// on any thread count, by units and by blocks.
    #[test]
    fn parallel_loops_give_the_serial_results_on_any_thread_count() {
        use crate::parallel::{Parallel, Serial};
        let f = |u: usize| ((u as f64).sqrt().sin(), u);
        let want = Serial.map_units(1001, f);
        for threads in [Some(1), Some(2), Some(3), None] {
            let e = Executor { threads, ..Default::default() };
            assert_eq!(e.map_units(1001, f), want);
            assert_eq!(e.map_blocks(1001, 7, |r| r.map(f).collect()), want);
        }
    }

    #[test]
    fn shards_resume_cancel_and_stores_merge_to_the_same_rows() {
        let m = serde_json::json!({"n": 23});
        let base = std::env::temp_dir().join(format!("hoplab-store-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let one = DirStore::new(base.join("one"), "t");
        let all = complete(ex(false, None).run(&one, &m, 23, compute).unwrap());
        assert_eq!(all.len(), 23);
        assert_eq!(all[7], compute(7).remove(0));
        // In memory, and on one thread: the same rows.
        let mem = MemoryStore::new();
        let e1 = Executor { threads: Some(1), ..ex(false, None) };
        assert_eq!(complete(e1.run(&mem, &m, 23, compute).unwrap()), all);
        // A second plain run into the same folder is refused; resume merges without work.
        assert!(ex(false, None).run::<Row, _>(&one, &m, 23, compute).is_err());
        assert_eq!(complete(ex(true, None).run::<Row, _>(&one, &m, 23, |_| panic!("no work left")).unwrap()), all);
        // Three shards in memory, their chunks merged in a fourth store.
        let mut merged = BTreeMap::new();
        for i in 0..3 {
            let s = MemoryStore::new();
            let out = ex(false, Some(Shard { index: i, count: 3 })).run(&s, &m, 23, compute).unwrap();
            assert!(matches!(out, Outcome::Partial { stop: Stop::ShardDone, .. }));
            merged.extend(s.into_chunks());
        }
        let back = MemoryStore::with_chunks(merged);
        assert_eq!(complete(ex(true, None).run::<Row, _>(&back, &m, 23, |_| panic!("no work")).unwrap()), all);
        // Stopped after two chunks, then resumed; and cancelled before any.
        let dir = DirStore::new(base.join("stopped"), "t");
        let stop = Executor { stop_after_chunks: Some(2), ..ex(false, None) };
        assert!(matches!(
            stop.run::<Row, _>(&dir, &m, 23, compute).unwrap(),
            Outcome::Partial { present: 2, total: 6, stop: Stop::StoppedAfterChunks(2) }
        ));
        std::fs::write(base.join("stopped/chunks/.t-00003.csv.part-1"), "garbage").unwrap();
        assert_eq!(complete(ex(true, None).run(&dir, &m, 23, compute).unwrap()), all);
        let flag = AtomicBool::new(true);
        let cancelled = Executor { cancel: Some(&flag), ..ex(false, None) };
        assert!(matches!(
            cancelled.run::<Row, _>(&MemoryStore::new(), &m, 23, compute).unwrap(),
            Outcome::Partial { present: 0, stop: Stop::Cancelled, .. }
        ));
        // Other parameters are refused.
        let err = ex(true, None).run::<Row, _>(&one, &serde_json::json!({"n": 24}), 23, compute).unwrap_err();
        assert!(err.to_string().contains("different sweep"), "{err}");
        let _ = std::fs::remove_dir_all(&base);
    }
}
