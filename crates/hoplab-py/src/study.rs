//! The sweep studies from Python: `hoplab.rough_sweep` and `hoplab.deadbeat` fill the library's
//! configs (`hoplab::study::{rough_sweep, deadbeat}`, the same structs as the CLI and scenario
//! files) and run them on the library's executor: into a folder (`out=`, resumable, the CLI's
//! bytes), in memory, or as shards whose chunks come back as bytes from other processes or
//! machines (`executor=`) and merge bit-identically. Rows cross as NumPy columns.

use hoplab::report::sweeps::{write_deadbeat, write_rough_sweep};
use hoplab::study::columns::{Column, Table};
use hoplab::study::deadbeat::DeadbeatConfig;
use hoplab::study::kinds::Kind;
use hoplab::study::rough_sweep::RoughSweepConfig;
use hoplab::study::{ChunkStore, DirStore, Executor, MemoryStore, Outcome, Shard, StudyError};
use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// A sweep study by its scenario kind.
enum Study {
    Rough(RoughSweepConfig),
    Deadbeat(DeadbeatConfig),
}

/// What a finished study hands to Python.
struct Finished {
    table: Table,
    summary: String,
    files: Vec<PathBuf>,
    /// Seconds spent running or merging the chunks (and summarising), and writing the files.
    run_seconds: f64,
    write_seconds: f64,
}

fn study_error(e: StudyError) -> PyErr {
    match e {
        StudyError::Param(p) => PyValueError::new_err(p.to_string()),
        other => PyRuntimeError::new_err(other.to_string()),
    }
}

impl Study {
    fn parse(kind: &str, config: &str) -> PyResult<Self> {
        let bad = |e: serde_json::Error| PyValueError::new_err(e.to_string());
        let s = match kind.parse::<Kind>().map_err(|e| PyValueError::new_err(e.to_string()))? {
            Kind::RoughSweep => Study::Rough(serde_json::from_str(config).map_err(bad)?),
            Kind::Deadbeat => Study::Deadbeat(serde_json::from_str(config).map_err(bad)?),
            other => {
                let why = format!("kind = {other}: give {} or {}", Kind::RoughSweep, Kind::Deadbeat);
                return Err(PyValueError::new_err(why));
            }
        };
        s.validate()?;
        Ok(s)
    }
    fn validate(&self) -> PyResult<()> {
        match self {
            Study::Rough(c) => c.validate().map(|_| ()),
            Study::Deadbeat(c) => c.validate().map(|_| ()),
        }
        .map_err(|e| PyValueError::new_err(e.to_string()))
    }
    fn name(&self) -> &'static str {
        match self {
            Study::Rough(_) => Kind::RoughSweep.name(),
            Study::Deadbeat(_) => Kind::Deadbeat.name(),
        }
    }
    fn chunk(&self) -> usize {
        match self {
            Study::Rough(c) => c.chunk,
            Study::Deadbeat(c) => c.chunk,
        }
    }
    fn manifest(&self) -> serde_json::Value {
        match self {
            Study::Rough(c) => c.validate().map(|s| c.manifest(&s)),
            Study::Deadbeat(c) => c.validate().map(|s| c.manifest(&s)),
        }
        .unwrap_or_default()
    }
    fn units(&self) -> usize {
        match self {
            Study::Rough(c) => c.units(),
            Study::Deadbeat(c) => c.units(),
        }
        .unwrap_or(0)
    }
    /// Runs the study; with `out`, writes its files there (the CLI's writer: the same files).
    fn run(
        &self,
        exec: &Executor,
        store: &dyn ChunkStore,
        out: Option<&PathBuf>,
    ) -> Result<Option<Finished>, StudyError> {
        let t0 = std::time::Instant::now();
        let finish = |table: Table, summary: String, write: &dyn Fn(&PathBuf) -> Result<Vec<PathBuf>, StudyError>| {
            let run_seconds = t0.elapsed().as_secs_f64();
            let files = out.map(write).transpose()?.unwrap_or_default();
            let write_seconds = t0.elapsed().as_secs_f64() - run_seconds;
            Ok::<_, StudyError>(Some(Finished { table, summary, files, run_seconds, write_seconds }))
        };
        match self {
            Study::Rough(c) => match c.run(exec, store)? {
                Outcome::Complete(r) => finish(r.table(), r.summary_json(), &|d| {
                    write_rough_sweep(&hoplab_files::Files, &r, d).map_err(|e| StudyError::Write(format!("{e:#}")))
                }),
                Outcome::Partial { .. } => Ok(None),
            },
            Study::Deadbeat(c) => match c.run(exec, store)? {
                Outcome::Complete(r) => finish(r.table(), r.summary_json(), &|d| {
                    write_deadbeat(&hoplab_files::Files, &r, d).map_err(|e| StudyError::Write(format!("{e:#}")))
                }),
                Outcome::Partial { .. } => Ok(None),
            },
        }
    }
}

/// Runs `work` on another thread with the GIL released; meanwhile calls `progress(done)` about
/// ten times a second and checks for Ctrl-C, which stops the executor (finished chunks are
/// kept) and is raised once the work has stopped.
fn detached<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&(dyn Fn(usize) + Sync), &AtomicBool) -> T + Send,
) -> PyResult<T> {
    let done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let tick = |n: usize| {
        done.fetch_add(n, Ordering::Relaxed);
    };
    std::thread::scope(|s| {
        let handle = s.spawn(|| work(&tick, &cancel));
        let mut raised: Option<PyErr> = None;
        loop {
            let finished = py.detach(|| {
                for _ in 0..10 {
                    if handle.is_finished() {
                        return true;
                    }
                    std::thread::sleep(std::time::Duration::from_millis(10));
                }
                handle.is_finished()
            });
            if let Some(p) = progress {
                if let Err(e) = p.call1((done.load(Ordering::Relaxed),)) {
                    raised.get_or_insert(e);
                    cancel.store(true, Ordering::Relaxed);
                }
            }
            if let Err(e) = py.check_signals() {
                raised.get_or_insert(e);
                cancel.store(true, Ordering::Relaxed);
            }
            if finished {
                break;
            }
        }
        let out = handle.join().map_err(|_| PyRuntimeError::new_err("the study panicked (a bug: please report it)"))?;
        match raised {
            Some(e) => Err(e),
            None => Ok(out),
        }
    })
}

/// Table columns as NumPy arrays (text and optional booleans as lists, None where missing).
fn columns<'py>(py: Python<'py>, t: Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, col) in t.columns {
        match col {
            Column::F64(v) => d.set_item(name, v.into_pyarray(py))?,
            Column::U64(v) => d.set_item(name, v.into_pyarray(py))?,
            Column::Bool(v) => d.set_item(name, v.into_pyarray(py))?,
            Column::OptBool(v) => d.set_item(name, PyList::new(py, v)?)?,
            Column::Str(v) => d.set_item(name, PyList::new(py, v)?)?,
        }
    }
    Ok(d)
}

/// The plan of a study: `(units, chunks, present)`, `present` the chunks already in `out`.
#[pyfunction]
#[pyo3(signature = (kind, config, out=None))]
pub fn study_plan(kind: &str, config: &str, out: Option<PathBuf>) -> PyResult<(usize, usize, Vec<usize>)> {
    let s = Study::parse(kind, config)?;
    let exec = Executor { chunk: s.chunk(), ..Default::default() };
    let units = s.units();
    let chunks = exec.chunks(units);
    let present = match out {
        Some(dir) => {
            let store = DirStore::new(dir, s.name());
            (0..chunks).filter(|&k| store.contains(k)).collect()
        }
        None => Vec::new(),
    };
    Ok((units, chunks, present))
}

/// Shard `index` of `count` of a study, in memory, skipping the chunks in `skip`; returns the new
/// chunks as `{k: bytes}` (what a worker process or a Dask task sends back).
#[pyfunction]
#[pyo3(signature = (kind, config, index, count, skip, threads=None))]
pub fn study_shard<'py>(
    py: Python<'py>,
    kind: &str,
    config: &str,
    index: usize,
    count: usize,
    skip: Vec<usize>,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let s = Study::parse(kind, config)?;
    if count == 0 || index >= count {
        return Err(PyValueError::new_err(format!("shard = {index}/{count}: need 0 <= i < N")));
    }
    let placeholder: BTreeMap<usize, Vec<u8>> = skip.iter().map(|&k| (k, Vec::new())).collect();
    // A pool of its own: a worker forked from a process that already ran a study (the default
    // ProcessPoolExecutor on Linux) inherits rayon's global pool without its threads.
    let threads = threads.or_else(|| std::thread::available_parallelism().ok().map(|n| n.get()));
    let store = MemoryStore::with_chunks(placeholder);
    let shard = Some(Shard { index, count });
    detached(py, None, |_, cancel| {
        let exec = Executor { chunk: s.chunk(), shard, threads, cancel: Some(cancel), ..Default::default() };
        s.run(&exec, &store, None)
    })?
    .map_err(study_error)?;
    let d = PyDict::new(py);
    for (k, bytes) in store.into_chunks() {
        if !skip.contains(&k) {
            d.set_item(k, PyBytes::new(py, &bytes))?;
        }
    }
    Ok(d)
}

/// Runs a study (see `hoplab.rough_sweep`): in `out` (resumable, the CLI's files) or in memory,
/// with `chunks` computed elsewhere put into the store first. Returns None when chunks are still
/// missing (a shard's part done, or stopped), else `{"columns", "summary" (as objects), "files"}`.
#[pyfunction]
#[pyo3(signature = (kind, config, *, out=None, chunks=None, shard=None, threads=None, progress=None, stop_after_chunks=None))]
#[allow(clippy::too_many_arguments)]
pub fn study_run<'py>(
    py: Python<'py>,
    kind: &str,
    config: &str,
    out: Option<PathBuf>,
    chunks: Option<BTreeMap<usize, Vec<u8>>>,
    shard: Option<(usize, usize)>,
    threads: Option<usize>,
    progress: Option<Bound<'py, PyAny>>,
    stop_after_chunks: Option<usize>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let s = Study::parse(kind, config)?;
    let shard = shard
        .map(|(index, count)| {
            if count == 0 || index >= count {
                Err(PyValueError::new_err(format!("shard = ({index}, {count}): need 0 <= i < N")))
            } else {
                Ok(Shard { index, count })
            }
        })
        .transpose()?;
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads = 0: give at least one thread"));
    }
    let finished = detached(py, progress.as_ref(), |tick, cancel| -> Result<Option<Finished>, StudyError> {
        let exec = Executor {
            chunk: s.chunk(),
            shard,
            resume: true,
            threads,
            progress: Some(tick),
            cancel: Some(cancel),
            stop_after_chunks,
        };
        match &out {
            Some(dir) => {
                let store = DirStore::new(dir.clone(), s.name());
                if let Some(chunks) = &chunks {
                    // Refuse a folder that holds another sweep before putting anything into it.
                    store.open(&s.manifest(), true, false)?;
                    for (k, bytes) in chunks {
                        store.put(*k, bytes.clone())?;
                    }
                }
                s.run(&exec, &store, Some(dir))
            }
            None => s.run(&exec, &MemoryStore::with_chunks(chunks.clone().unwrap_or_default()), None),
        }
    })?
    .map_err(study_error)?;
    let Some(f) = finished else { return Ok(None) };
    let d = PyDict::new(py);
    let t0 = std::time::Instant::now();
    d.set_item("columns", columns(py, f.table)?)?;
    let seconds = PyDict::new(py);
    seconds.set_item("run", f.run_seconds)?;
    seconds.set_item("write", f.write_seconds)?;
    seconds.set_item("columns", t0.elapsed().as_secs_f64())?;
    d.set_item("seconds", seconds)?;
    // The summary as objects, read from the very text summary.json holds.
    let summary: serde_json::Value =
        serde_json::from_str(&f.summary).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    d.set_item("summary", crate::value(py, &summary)?)?;
    d.set_item("files", f.files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>())?;
    Ok(Some(d))
}
