//! `hoplab._hoplab`: the extension module behind the Python package. Thin: every default and
//! check comes from `hoplab::experiment` (as for the CLI), every number from the library. Arrays
//! arrive already broadcast (by the Python layer) as 1-D float64; element-wise work runs on
//! the library's executor (rayon) with the GIL released, in element order, so results are the CLI's to the bit and
//! do not depend on the number of threads. Invalid arguments raise `ValueError` naming the
//! parameter; a fall is a result (a code), never an exception.

// Element loops index several input columns at once.
#![allow(clippy::needless_range_loop)]

use hoplab::analysis::gaits::fixed_point::{
    fixed_points as find_gaits, FixedPoint, FixedPointError, Options, Unknowns,
};
use hoplab::analysis::gaits::stability_map::{stability_map as map_cells, Grid};
use hoplab::analysis::gaits::trajectory::{simulate, PhaseName};
use hoplab::experiment;
use hoplab::ground::{Profile, Terrain};
use hoplab::hybrid::lanes::LaneMode;
use hoplab::hybrid::Settings;
use hoplab::models::apex_map::Apex;
use hoplab::models::apex_map::Target;
use hoplab::models::apex_map::{run_strides_batch, LegEvent, Stride};
use hoplab::models::{Control, Model, ModelKind};
use hoplab::parallel::Parallel;
use hoplab::params::ParamError;
use hoplab::study::Executor;
use numpy::{IntoPyArray, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

mod study;

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A SLIP-family model, its damping and the settings, from the keyword arguments.
fn setup(model: &str, k: f64, c: Option<f64>, rtol: Option<f64>) -> PyResult<(ModelKind, Model, f64, Settings)> {
    let kind = model.parse::<ModelKind>().map_err(value_error)?;
    let (m, c) = experiment::model(kind, k, c).map_err(value_error)?;
    let settings = experiment::settings(rtol.unwrap_or(experiment::DEFAULT_RTOL)).map_err(value_error)?;
    Ok((kind, m, c, settings))
}

fn terrain(id: Option<usize>) -> PyResult<Profile> {
    match id {
        None | Some(0) => Ok(Profile::Flat),
        Some(i) => Profile::paper(i).map_err(value_error),
    }
}

/// Checks element `i` of an array argument and names it in the error.
fn at(name: &str, i: usize, n: usize, e: ParamError) -> PyErr {
    if n == 1 {
        value_error(e)
    } else {
        value_error(format!("{name}[{i}]: {e}"))
    }
}

/// The outcome of one element: the last apex (NaN after a fall), strides done, the fall code,
/// and the touchdown and liftoff of the last stride.
struct Element {
    z: f64,
    vy: f64,
    done: u64,
    fall: &'static str,
    touchdown: Option<LegEvent>,
    liftoff: Option<LegEvent>,
}

fn element(strides: &[Stride]) -> Element {
    let done = strides.iter().filter(|s| s.next.is_ok()).count() as u64;
    let last = strides.last();
    let (z, vy, fall) = match last.map(|s| &s.next) {
        Some(Ok(a)) => (a.z, a.vy, ""),
        Some(Err(f)) => (f64::NAN, f64::NAN, f.code().as_str()),
        None => (f64::NAN, f64::NAN, ""),
    };
    Element { z, vy, done, fall, touchdown: last.and_then(|s| s.touchdown), liftoff: last.and_then(|s| s.liftoff) }
}

/// The nine fields of a leg event (touchdown, liftoff), as the CLI's JSON names them.
type LegField = fn(&LegEvent) -> f64;
const LEG_FIELDS: [(&str, LegField); 9] = [
    ("t", |e| e.t),
    ("y", |e| e.y),
    ("z", |e| e.z),
    ("ydot", |e| e.ydot),
    ("zdot", |e| e.zdot),
    ("r", |e| e.r),
    ("theta", |e| e.theta),
    ("rdot", |e| e.rdot),
    ("thetadot", |e| e.thetadot),
];

/// The nine columns of a leg event (NaN where there is none).
fn leg_events<'py>(py: Python<'py>, events: &[Option<LegEvent>]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, f) in LEG_FIELDS {
        let col: Vec<f64> = events.iter().map(|e| e.as_ref().map_or(f64::NAN, f)).collect();
        d.set_item(name, col.into_pyarray(py))?;
    }
    Ok(d)
}

/// Paper 2, eqs. 28-32, element-wise over broadcast 1-D arrays (see `hoplab.apex_map`).
#[pyfunction]
#[pyo3(signature = (model, z, vy, theta, alpha, c0, c1, *, k, c, strides, rtol, terrain_id))]
#[allow(clippy::too_many_arguments)]
fn apex_map<'py>(
    py: Python<'py>,
    model: &str,
    z: PyReadonlyArray1<'py, f64>,
    vy: PyReadonlyArray1<'py, f64>,
    theta: PyReadonlyArray1<'py, f64>,
    alpha: PyReadonlyArray1<'py, f64>,
    c0: PyReadonlyArray1<'py, f64>,
    c1: PyReadonlyArray1<'py, f64>,
    k: f64,
    c: Option<f64>,
    strides: usize,
    rtol: Option<f64>,
    terrain_id: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (kind, m, _, settings) = setup(model, k, c, rtol)?;
    let ground = terrain(terrain_id)?;
    experiment::strides(strides, experiment::MAX_STRIDES).map_err(value_error)?;
    let cols = [z.as_slice()?, vy.as_slice()?, theta.as_slice()?, alpha.as_slice()?, c0.as_slice()?, c1.as_slice()?];
    let n = cols[0].len();
    if cols.iter().any(|c| c.len() != n) {
        return Err(value_error("z, vy, theta, alpha, c0, c1 must have one length after broadcasting"));
    }
    let mut inputs = Vec::with_capacity(n);
    for i in 0..n {
        let control = experiment::control(kind, cols[2][i], cols[3][i], cols[4][i], cols[5][i])
            .map_err(|e| at(e.field, i, n, e))?;
        let apex = Apex::new(cols[0][i], cols[1][i]).map_err(|e| at(e.field, i, n, e))?;
        inputs.push((apex, control));
    }
    // Lane-batched (hybrid::lanes): the same bits as one run at a time, in input order.
    let out: Vec<Element> = py.detach(|| {
        run_strides_batch(&m, &ground, &inputs, strides, &settings, LaneMode::current(), &Executor::default())
            .iter()
            .map(|r| element(r))
            .collect()
    });
    let d = PyDict::new(py);
    d.set_item("z", out.iter().map(|e| e.z).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("vy", out.iter().map(|e| e.vy).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("strides_completed", out.iter().map(|e| e.done).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("fall_code", PyList::new(py, out.iter().map(|e| e.fall))?)?;
    d.set_item("touchdown", leg_events(py, &out.iter().map(|e| e.touchdown).collect::<Vec<_>>())?)?;
    d.set_item("liftoff", leg_events(py, &out.iter().map(|e| e.liftoff).collect::<Vec<_>>())?)?;
    Ok(d)
}

/// One stride from an apex at (t, y, z, vy): the next apex or the fall, with touchdown and
/// liftoff (see `hoplab.Model.stride`).
#[pyfunction]
#[pyo3(signature = (model, t, y, z, vy, theta, alpha, c0, c1, *, k, c, rtol, terrain_id))]
#[allow(clippy::too_many_arguments)]
fn stride<'py>(
    py: Python<'py>,
    model: &str,
    t: f64,
    y: f64,
    z: f64,
    vy: f64,
    theta: f64,
    alpha: f64,
    c0: f64,
    c1: f64,
    k: f64,
    c: Option<f64>,
    rtol: Option<f64>,
    terrain_id: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let (kind, m, _, settings) = setup(model, k, c, rtol)?;
    let ground = terrain(terrain_id)?;
    let control = experiment::control(kind, theta, alpha, c0, c1).map_err(value_error)?;
    let mut apex = Apex::new(z, vy).map_err(value_error)?;
    (apex.t, apex.y) =
        (hoplab::params::finite("t", t).map_err(value_error)?, hoplab::params::finite("y", y).map_err(value_error)?);
    let s = py.detach(|| hoplab::models::apex_map::stride(&m, &ground, apex, &control, &settings, None));
    let d = PyDict::new(py);
    match &s.next {
        Ok(a) => {
            for (key, v) in [("t", a.t), ("y", a.y), ("z", a.z), ("vy", a.vy)] {
                d.set_item(key, v)?;
            }
            d.set_item("fall_code", "")?;
        }
        Err(f) => {
            d.set_item("fall_code", f.code().as_str())?;
            d.set_item("fall", f.to_string())?;
        }
    }
    let event = |e: &Option<LegEvent>| -> PyResult<Option<Bound<'py, PyDict>>> {
        let Some(e) = e else { return Ok(None) };
        let x = PyDict::new(py);
        for (key, f) in LEG_FIELDS {
            x.set_item(key, f(e))?;
        }
        Ok(Some(x))
    };
    d.set_item("touchdown", event(&s.touchdown)?)?;
    d.set_item("liftoff", event(&s.liftoff)?)?;
    d.set_item("toe", s.toe)?;
    Ok(d)
}

fn gait<'py>(py: Python<'py>, kind: ModelKind, fp: &FixedPoint) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let u = fp.control;
    d.set_item("theta", u.theta_td)?;
    d.set_item("alpha", (kind == ModelKind::TdSlip).then_some(u.alpha))?;
    d.set_item("c0", (kind == ModelKind::MdSlip).then_some(u.c0))?;
    d.set_item("c1", (kind == ModelKind::MdSlip).then_some(u.c1))?;
    let e = fp.stability.eigenvalues;
    d.set_item("eigenvalues", [(e[0].re, e[0].im), (e[1].re, e[1].im)])?;
    d.set_item("jacobian", fp.jacobian)?;
    d.set_item("jacobian_method", fp.jacobian_method.label())?;
    d.set_item("stable", fp.stability.stable)?;
    d.set_item("trivial_eigenvalue", fp.stability.trivial)?;
    d.set_item("max_abs_eigenvalue", fp.stability.max_abs)?;
    d.set_item("residual", fp.residual)?;
    d.set_item("stance_time", fp.stance_time)?;
    d.set_item("theta_lo", fp.theta_lo)?;
    Ok(d)
}

/// Paper 2, eq. 37: the periodic gaits through (z, vy) with their stability (see
/// `hoplab.fixed_points`). Returns (gaits, reason): no gait is an answer with its reason.
#[pyfunction]
#[pyo3(signature = (model, z, vy, *, k, c, theta, rtol, step))]
#[allow(clippy::too_many_arguments)]
fn fixed_points<'py>(
    py: Python<'py>,
    model: &str,
    z: f64,
    vy: f64,
    k: f64,
    c: Option<f64>,
    theta: Option<f64>,
    rtol: Option<f64>,
    step: Option<f64>,
) -> PyResult<(Bound<'py, PyList>, Option<String>)> {
    let (kind, m, _, settings) = setup(model, k, c, rtol)?;
    let unknowns = match (kind, theta) {
        (ModelKind::MdSlip, Some(theta)) => {
            Control::slip(theta).validate().map_err(value_error)?;
            Unknowns::MdC0C1 { theta }
        }
        (_, Some(_)) => {
            return Err(value_error(
                "theta is solved for, not given, except for md-slip (where it fixes the touchdown angle and C0, C1 are solved)",
            ))
        }
        _ => match Unknowns::natural(&m) {
            Ok(u) => u,
            Err(e) => return Ok((PyList::empty(py), Some(e.to_string()))),
        },
    };
    let mut o = Options::with_settings(settings);
    if let Some(h) = step {
        if !(h.is_finite() && h > 0.0 && h < 0.1) {
            return Err(value_error(format!(
                "step = {h}: the Jacobian step must be a small positive number (the paper uses 1e-5)"
            )));
        }
        o.jacobian_step = h;
        o.exact_jacobian = false; // a step asks for the paper's finite differences
    }
    match py.detach(|| find_gaits(&m, Target { z, vy }, unknowns, &o)) {
        Ok(fps) => {
            let list = PyList::empty(py);
            for fp in &fps {
                list.append(gait(py, kind, fp)?)?;
            }
            Ok((list, None))
        }
        Err(FixedPointError::InvalidTarget(why)) => Err(value_error(why)),
        Err(e @ FixedPointError::NoFixedPoint(_)) => Ok((PyList::empty(py), Some(e.to_string()))),
    }
}

/// Sampled strides (see `hoplab.trajectory`): columns of the body path and the leg.
#[pyfunction]
#[pyo3(signature = (model, z, vy, theta, alpha, c0, c1, *, k, c, strides, dt, rtol, terrain_id))]
#[allow(clippy::too_many_arguments)]
fn trajectory<'py>(
    py: Python<'py>,
    model: &str,
    z: f64,
    vy: f64,
    theta: f64,
    alpha: f64,
    c0: f64,
    c1: f64,
    k: f64,
    c: Option<f64>,
    strides: usize,
    dt: f64,
    rtol: Option<f64>,
    terrain_id: Option<usize>,
) -> PyResult<(Bound<'py, PyDict>, Option<String>)> {
    let (kind, m, _, settings) = setup(model, k, c, rtol)?;
    let ground = terrain(terrain_id)?;
    let control = experiment::control(kind, theta, alpha, c0, c1).map_err(value_error)?;
    let apex = Apex::new(z, vy).map_err(value_error)?;
    experiment::strides(strides, experiment::MAX_TRAJECTORY_STRIDES).map_err(value_error)?;
    let duration = experiment::strides_duration(&m, &ground, apex, &control, strides, &settings);
    experiment::sample_dt(dt, duration, strides).map_err(value_error)?;
    let tr = py.detach(|| simulate(&m, &ground, apex, &control, strides, dt, &settings));
    let s = &tr.samples;
    let d = PyDict::new(py);
    d.set_item("stride", s.iter().map(|p| p.stride as u64).collect::<Vec<_>>().into_pyarray(py))?;
    let phases = s.iter().map(|p| match p.phase {
        PhaseName::Flight => "flight",
        PhaseName::Stance => "stance",
    });
    d.set_item("phase", PyList::new(py, phases)?)?;
    type Field = fn(&hoplab::analysis::gaits::trajectory::PathSample) -> f64;
    let fields: [(&str, Field); 9] = [
        ("t", |p| p.t),
        ("y", |p| p.y),
        ("z", |p| p.z),
        ("ydot", |p| p.ydot),
        ("zdot", |p| p.zdot),
        ("r", |p| p.r),
        ("theta", |p| p.theta),
        ("torque", |p| p.torque),
        ("dr_act", |p| p.dr_act),
    ];
    for (name, f) in fields {
        d.set_item(name, s.iter().map(f).collect::<Vec<_>>().into_pyarray(py))?;
    }
    let fall = tr.strides.last().and_then(|s| s.next.as_ref().err()).map(|f| f.code().to_string());
    Ok((d, fall))
}

/// Paper 2, Figs. 5-7: the preferred gait and its stability on every cell of an apex grid (see
/// `hoplab.stability_map`).
#[pyfunction]
#[pyo3(signature = (model, *, k, c, nz, nvy, z_min, z_max, vy_min, vy_max, rtol))]
#[allow(clippy::too_many_arguments)]
fn stability_map<'py>(
    py: Python<'py>,
    model: &str,
    k: f64,
    c: Option<f64>,
    nz: usize,
    nvy: usize,
    z_min: f64,
    z_max: f64,
    vy_min: f64,
    vy_max: f64,
    rtol: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (_, m, _, settings) = setup(model, k, c, rtol)?;
    // The plan of `hoplab stability-map` (study::gaits): a bounded grid, a gait search per cell.
    let size = hoplab::study::grid::GridSize::new(nz, nvy).map_err(value_error)?;
    let cells = size.cells() as f64;
    hoplab::study::plan::Plan::units(size.cells())
        .work("grid", cells, cells * hoplab::study::plan::GAIT_SEARCH, "the gait searches")
        .map_err(value_error)?;
    let grid = Grid { z_min, z_max, nz, vy_min, vy_max, nvy };
    grid.validate().map_err(value_error)?;
    let unknowns = Unknowns::natural(&m).map_err(|e| value_error(format!("model {model}: {e}")))?;
    let options = Options::with_settings(settings);
    let cells =
        py.detach(|| map_cells(&m, unknowns, &grid, &options, &|| {}, &Executor::default())).map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("iz", cells.iter().map(|c| c.iz as u64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("ivy", cells.iter().map(|c| c.ivy as u64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("z", cells.iter().map(|c| c.z).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("vy", cells.iter().map(|c| c.vy).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("n_gaits", cells.iter().map(|c| c.n_gaits as u64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("stable", cells.iter().map(|c| c.stable()).collect::<Vec<_>>().into_pyarray(py))?;
    type Field = fn(&FixedPoint) -> f64;
    let fields: [(&str, Field); 6] = [
        ("theta_td", |g| g.control.theta_td),
        ("alpha", |g| g.control.alpha),
        ("c0", |g| g.control.c0),
        ("c1", |g| g.control.c1),
        ("max_abs_eigenvalue", |g| g.stability.max_abs),
        ("residual", |g| g.residual),
    ];
    for (name, f) in fields {
        let col: Vec<f64> = cells.iter().map(|c| c.gait.as_ref().map_or(f64::NAN, f)).collect();
        d.set_item(name, col.into_pyarray(py))?;
    }
    let reasons = cells.iter().map(|c| c.gait.as_ref().err().map(|e| e.reason()).unwrap_or_default());
    d.set_item("reason", PyList::new(py, reasons)?)?;
    Ok(d)
}

/// The kind table (`hoplab::study::kinds::KINDS`): every kind as (its variant, its name), so that
/// Python compares kinds by `Kind.RoughSweep`, never by spelling a name.
#[pyfunction]
fn kinds() -> Vec<(String, &'static str)> {
    hoplab::study::kinds::KINDS.iter().map(|(k, name, _)| (format!("{k:?}"), *name)).collect()
}

/// Parses and validates a scenario (TOML text); returns its kind. Errors name the field.
#[pyfunction]
fn scenario_kind(text: &str) -> PyResult<&'static str> {
    Ok(hoplab::scenario::Scenario::parse(text).map_err(value_error)?.kind().name())
}

/// A paper-2 scenario's config with every default applied (what its command runs), its title,
/// and what the command derives from it (the versus model's damping), as a dict: the Python
/// layer runs the scenario from these, with no defaults of its own.
#[pyfunction]
fn paper2_fields<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    use hoplab::scenario::{Paper2Scenario, Scenario};
    let Scenario::Paper2(p) = Scenario::parse(text).map_err(value_error)? else {
        return Err(value_error("kind: not a paper-2 scenario"));
    };
    let d = PyDict::new(py);
    d.set_item("title", p.title())?;
    let fields = match &p {
        Paper2Scenario::Apex(a) => object(py, a)?,
        Paper2Scenario::FixedPoint(a) => object(py, a)?,
        Paper2Scenario::StabilityMap(a) => {
            d.set_item("grid_n", (a.grid.nz, a.grid.nvy))?;
            d.set_item("versus_c", a.versus.map(|m| experiment::versus_c(m, a.c)))?;
            object(py, a)?
        }
        Paper2Scenario::RoughSweep(a) => object(py, a)?,
        Paper2Scenario::Deadbeat(a) => object(py, a)?,
    };
    d.set_item("fields", fields)?;
    Ok(d.into_any())
}

/// A serialisable value as the Python object its JSON reads as (dict, list, float, int, str,
/// bool, None; struct fields in their order): records cross the boundary as objects, never as
/// JSON text. Non-finite numbers become None, as in the JSON files the CLI writes.
fn object<'py, T: serde::Serialize + ?Sized>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let o = pythonize::pythonize(py, v).map_err(|e| PyValueError::new_err(e.to_string()))?;
    finite_or_none(py, o)
}

fn finite_or_none<'py>(py: Python<'py>, o: Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(f) = o.cast::<pyo3::types::PyFloat>() {
        return Ok(if f.value().is_finite() { o } else { py.None().into_bound(py) });
    }
    if let Ok(tuple) = o.cast::<pyo3::types::PyTuple>() {
        // JSON has no tuples: a pair reads back as a list.
        let l = PyList::new(py, tuple.iter())?;
        return finite_or_none(py, l.into_any());
    }
    if let Ok(l) = o.cast::<PyList>() {
        for i in 0..l.len() {
            l.set_item(i, finite_or_none(py, l.get_item(i)?)?)?;
        }
    } else if let Ok(d) = o.cast::<PyDict>() {
        let items: Vec<_> = d.iter().collect();
        for (k, v) in items {
            d.set_item(k, finite_or_none(py, v)?)?;
        }
    }
    Ok(o)
}

/// A JSON value (a summary read back from the text its file holds) as Python objects.
pub(crate) fn value<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as V;
    Ok(match v {
        V::Null => py.None().into_bound(py),
        V::Bool(b) => pyo3::types::PyBool::new(py, *b).to_owned().into_any(),
        V::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(u)) => u.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        V::String(s) => s.into_pyobject(py)?.into_any(),
        V::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(value(py, x)?)?;
            }
            l.into_any()
        }
        V::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, value(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Runs a setpoint-map (its `cells`) or monte-carlo scenario (its `levels`), the same records
/// as `hoplab run --json`, as a dict; in parallel, the GIL released.
#[pyfunction]
fn run_monopod_study<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    use hoplab::scenario::Scenario;
    let Scenario::Monopod(s) = Scenario::parse(text).map_err(value_error)? else {
        return Err(value_error("kind: not a setpoint-map or monte-carlo scenario"));
    };
    let d = PyDict::new(py);
    d.set_item("title", &s.title)?;
    if s.map.is_some() {
        let cells = py.detach(|| s.run_map(&|| {})).map_err(value_error)?;
        d.set_item("cells", object(py, &cells)?)?;
        Ok(d.into_any())
    } else if s.monte_carlo.is_some() {
        let levels = py.detach(|| s.run_monte_carlo(&|| {})).map_err(value_error)?;
        d.set_item("levels", object(py, &levels)?)?;
        Ok(d.into_any())
    } else {
        Err(value_error("kind: not a setpoint-map or monte-carlo scenario"))
    }
}

/// The paper's value of a sweep summary's field (paper 2, Tables 4-6: `fail_pct`,
/// `returned_pct_robust`, ...; Table 7: `p_z_mean`, `p_a_std`, ...) for a model on a terrain, or
/// None where the paper has none: the one copy of the tables, in the library.
#[pyfunction]
fn paper_value(model: &str, terrain: usize, field: &str) -> PyResult<Option<f64>> {
    let kind = model.parse::<ModelKind>().map_err(value_error)?;
    Ok(hoplab::study::rough_sweep::paper_value(kind, terrain, field)
        .or_else(|| hoplab::study::deadbeat::paper_value(kind, terrain, field)))
}

/// Runs a scenario file into the folder `out`: the library's one route of `hoplab run FILE
/// --out DIR`, with the CLI's writer of figures and tables, so the two write the same bytes.
/// `name` is the file's name as paper 1's summaries record it. A chunked study resumes the
/// finished chunks in `out`; `shard` = (i, n) computes shard i of n. Returns the summary, or
/// None while other shards' chunks are missing.
#[pyfunction]
#[pyo3(signature = (text, name, out, shard=None, threads=None, stop_after_chunks=None))]
fn run_into<'py>(
    py: Python<'py>,
    text: &str,
    name: &str,
    out: &str,
    shard: Option<(usize, usize)>,
    threads: Option<usize>,
    stop_after_chunks: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    use hoplab::report::run::{run, Front};
    use hoplab::scenario::Scenario;
    use hoplab::study::{Executor, Outcome, Shard};
    let scenario = Scenario::parse(text).map_err(value_error)?;
    let shard = shard.map(|(i, n)| format!("{i}/{n}").parse::<Shard>()).transpose().map_err(value_error)?;
    let exec = Executor { shard, resume: true, threads, stop_after_chunks, ..Default::default() };
    let front = Front { output: &hoplab_files::Files, progress: &hoplab::study::executor::Quiet, exec, chunk: None };
    let dir = std::path::Path::new(out);
    match py.detach(|| run(&scenario, name, dir, &front)).map_err(|e| value_error(format!("{e:#}")))? {
        Outcome::Complete(ran) => {
            let summary: serde_json::Value = serde_json::from_str(&ran.summary).map_err(value_error)?;
            object(py, &summary)
        }
        Outcome::Partial { .. } => Ok(py.None().into_bound(py)),
    }
}

/// Runs a monopod or simple-monopod scenario (paper 1): per controller, its per-stride records,
/// region summary (monopod), time series (monopod, with `sample_dt`) and outcome, as a dict
/// (the Python layer turns the records into DataFrames).
#[pyfunction]
fn run_monopod<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    use hoplab::scenario::Scenario;
    let scenario = Scenario::parse(text).map_err(value_error)?;
    let mut runs = Vec::new();
    match &scenario {
        Scenario::Monopod(s) if s.map.is_some() || s.monte_carlo.is_some() => {
            return Err(value_error("kind: a setpoint-map or monte-carlo scenario runs with run_monopod_study"));
        }
        Scenario::Monopod(s) => {
            for &c in &s.controllers {
                let run = py.detach(|| s.run(c)).map_err(value_error)?;
                let r = PyDict::new(py);
                r.set_item("controller", &run.controller)?;
                r.set_item("fell", run.fell.map(|f| f.to_string()))?;
                r.set_item("energy_balance_error", object(py, &run.energy_balance_error)?)?;
                r.set_item("max_torque", object(py, &run.max_torque)?)?;
                r.set_item("regions", object(py, &s.regions(&run))?)?;
                r.set_item("strides", object(py, &run.strides)?)?;
                r.set_item("series", object(py, &run.samples)?)?;
                runs.push(r);
            }
        }
        Scenario::SimpleMonopod(s) => {
            for &c in &s.controllers {
                let run = py.detach(|| s.run(c)).map_err(value_error)?;
                let r = PyDict::new(py);
                r.set_item("controller", &run.controller)?;
                r.set_item("fell", run.fell.map(|f| f.to_string()))?;
                r.set_item("max_torque", object(py, &run.max_torque)?)?;
                r.set_item("strides", object(py, &run.strides)?)?;
                runs.push(r);
            }
        }
        _ => return Err(value_error("run_monopod takes a monopod or simple-monopod scenario")),
    }
    let d = PyDict::new(py);
    d.set_item("title", scenario.title())?;
    d.set_item("runs", PyList::new(py, runs)?)?;
    Ok(d.into_any())
}

/// Paper 1, Sect. 3 (see `hoplab.drop`): a ball (`ball` = mass) or the two-body system (`upper`,
/// `lower`) dropped onto compliant ground; the outcome (a dict) and its samples (a list of dicts).
#[pyfunction(name = "drop")]
#[pyo3(signature = (*, ball, upper, lower, height, ground, kg, ca, n, lambda_, a, beta, bg, k, length, leg_damping, gravity, rtol, dt))]
#[allow(clippy::too_many_arguments)]
fn drop_body<'py>(
    py: Python<'py>,
    ball: Option<f64>,
    upper: Option<f64>,
    lower: Option<f64>,
    height: f64,
    ground: &str,
    kg: f64,
    ca: f64,
    n: f64,
    lambda_: f64,
    a: Option<f64>,
    beta: f64,
    bg: f64,
    k: f64,
    length: f64,
    leg_damping: f64,
    gravity: f64,
    rtol: f64,
    dt: f64,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    use hoplab::analysis::contact::drop::BallDrop;
    use hoplab::analysis::contact::two_body_drop::TwoBodyDrop;
    let ground = experiment::drop_ground(ground, kg, ca, n, lambda_, a, beta, bg).map_err(value_error)?;
    let settings = experiment::drop_settings(rtol).map_err(value_error)?;
    hoplab::params::non_negative("dt", dt).map_err(value_error)?;
    if dt > 0.0 {
        // The series covers at most the impact (a ball) or the whole run (two bodies): 10 s.
        let longest =
            hoplab::analysis::contact::drop::MAX_IMPACT_TIME.max(hoplab::analysis::contact::two_body_drop::MAX_TIME);
        hoplab::study::plan::Plan::default()
            .samples("dt", dt, longest, hoplab::study::plan::SAMPLE_BYTES, "the drop's series")
            .map_err(value_error)?;
    }
    match (ball, upper, lower) {
        (Some(mass), None, None) => {
            let d = BallDrop { mass, height, gravity, ground };
            d.validate().map_err(value_error)?;
            let out = py.detach(|| d.run(&settings, dt)).map_err(value_error)?;
            Ok((object(py, &out)?, object(py, &out.samples)?))
        }
        (None, Some(upper), Some(lower)) => {
            let d = TwoBodyDrop { upper, lower, k, length, damping: leg_damping, height, gravity, ground };
            d.validate().map_err(value_error)?;
            let out = py.detach(|| d.run(&settings, dt)).map_err(value_error)?;
            Ok((object(py, &out)?, object(py, &out.samples)?))
        }
        _ => Err(value_error(
            "ball: give ball (the dropped mass, kg) for a single body, or upper and lower (kg) for the two-body system",
        )),
    }
}

/// The library's defaults, for the Python signatures.
#[pyfunction]
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("k", experiment::DEFAULT_K)?;
    d.set_item("rtol", experiment::DEFAULT_RTOL)?;
    let grid = Grid::paper(100, 100);
    d.set_item("grid", (grid.z_min, grid.z_max, grid.vy_min, grid.vy_max))?;
    Ok(d)
}

/// Heights of a paper terrain (1-7) at `y` (see `hoplab.terrain_height`).
#[pyfunction]
fn terrain_height<'py>(
    py: Python<'py>,
    id: usize,
    y: PyReadonlyArray1<'py, f64>,
) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
    let p = terrain(Some(id))?;
    Ok(y.as_slice()?.iter().map(|&v| p.height(v)).collect::<Vec<_>>().into_pyarray(py))
}

/// An axis from an optional 1-D array.
fn axis_of(a: Option<PyReadonlyArray1<'_, f64>>) -> PyResult<Option<hoplab::study::grid::AxisSpec>> {
    a.map(|a| Ok(hoplab::study::grid::AxisSpec::Values(a.as_slice()?.to_vec()))).transpose()
}

/// Viability (see `hoplab.viability`): flat arrays over the pairs and states, the grid shapes,
/// and the summary as JSON text.
#[pyfunction]
#[pyo3(signature = (model, *, k, c, rtol, energy, s_grid, z_grid, vy_grid, theta_grid, alpha_grid, c0_grid, c1_grid))]
#[allow(clippy::too_many_arguments)]
fn viability<'py>(
    py: Python<'py>,
    model: &str,
    k: f64,
    c: Option<f64>,
    rtol: Option<f64>,
    energy: Option<f64>,
    s_grid: Option<PyReadonlyArray1<'py, f64>>,
    z_grid: Option<PyReadonlyArray1<'py, f64>>,
    vy_grid: Option<PyReadonlyArray1<'py, f64>>,
    theta_grid: PyReadonlyArray1<'py, f64>,
    alpha_grid: Option<PyReadonlyArray1<'py, f64>>,
    c0_grid: Option<PyReadonlyArray1<'py, f64>>,
    c1_grid: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    use hoplab::study::grid::AxisSpec;
    use hoplab::study::robustness::ViabilityConfig;
    let config = ViabilityConfig {
        kind: None,
        title: None,
        model: model.parse::<ModelKind>().map_err(value_error)?,
        k,
        c,
        rtol: rtol.unwrap_or(experiment::DEFAULT_RTOL),
        energy,
        s: axis_of(s_grid)?,
        z: axis_of(z_grid)?,
        vy: axis_of(vy_grid)?,
        theta: AxisSpec::Values(theta_grid.as_slice()?.to_vec()),
        alpha: axis_of(alpha_grid)?,
        c0: axis_of(c0_grid)?,
        c1: axis_of(c1_grid)?,
    };
    let study = config.build().map_err(value_error)?;
    let r = py.detach(|| study.run(config.model, &|| {}));
    let d = PyDict::new(py);
    d.set_item("q_fail", r.map.fail.clone().into_pyarray(py))?;
    d.set_item("q_viable", r.viability.q_viable.clone().into_pyarray(py))?;
    d.set_item("q_map", r.map.next_bin.iter().map(|&b| b as i64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("q_measure", r.viability.q_measure.clone().into_pyarray(py))?;
    d.set_item("next_state", r.map.next_state.clone().into_pyarray(py))?;
    d.set_item("s_viable", r.viability.s_viable.clone().into_pyarray(py))?;
    d.set_item("s_measure", r.viability.s_measure.clone().into_pyarray(py))?;
    d.set_item("state_shape", r.grids.states.iter().map(|a| a.len()).collect::<Vec<_>>())?;
    d.set_item("action_shape", r.grids.actions.iter().map(|a| a.len()).collect::<Vec<_>>())?;
    d.set_item("state_names", r.grids.states.iter().map(|a| a.name).collect::<Vec<_>>())?;
    d.set_item("action_names", r.grids.actions.iter().map(|a| a.name).collect::<Vec<_>>())?;
    d.set_item("summary", object(py, &r.summary)?)?;
    Ok(d)
}

/// Basins (see `hoplab.basins`): one gait's arrivals, or every cell's basin share.
#[pyfunction]
#[pyo3(signature = (model, *, k, c, rtol, z, vy, cells, states_z, states_vy, states_s, strides, tolerance))]
#[allow(clippy::too_many_arguments)]
fn basins<'py>(
    py: Python<'py>,
    model: &str,
    k: f64,
    c: Option<f64>,
    rtol: Option<f64>,
    z: Option<f64>,
    vy: Option<f64>,
    cells: Option<(usize, usize)>,
    states_z: Option<PyReadonlyArray1<'py, f64>>,
    states_vy: Option<PyReadonlyArray1<'py, f64>>,
    states_s: Option<PyReadonlyArray1<'py, f64>>,
    strides: usize,
    tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    use hoplab::analysis::robustness::basins::{Arrival, BasinRule};
    use hoplab::study::robustness::BasinsConfig;
    let config = BasinsConfig {
        kind: None,
        title: None,
        model: model.parse::<ModelKind>().map_err(value_error)?,
        k,
        c,
        rtol: rtol.unwrap_or(1e-10),
        z,
        vy,
        cells,
        states_z: axis_of(states_z)?,
        states_vy: axis_of(states_vy)?,
        states_s: axis_of(states_s)?,
        rule: BasinRule { strides, tolerance },
    };
    let study = config.build().map_err(value_error)?;
    let d = PyDict::new(py);
    if cells.is_none() {
        let (row, basin) = py.detach(|| study.basin_of(0, None));
        let Some(b) = basin else {
            return Err(value_error(format!(
                "no flat-ground gait of {model} through (z = {}, vy = {})",
                row.z, row.vy
            )));
        };
        let (_, _, target) = study.gaits[0];
        let apex: Vec<(f64, f64)> = (0..study.states.len()).map(|i| study.states.apex(i, target)).collect();
        d.set_item("z", apex.iter().map(|a| a.0).collect::<Vec<_>>().into_pyarray(py))?;
        d.set_item("vy", apex.iter().map(|a| a.1).collect::<Vec<_>>().into_pyarray(py))?;
        let code = |a: &Arrival| match a {
            Arrival::Converged => "converged",
            Arrival::Settled => "settled",
            Arrival::Elsewhere => "elsewhere",
            Arrival::Fell => "fell",
        };
        d.set_item("arrival", PyList::new(py, b.arrivals.iter().map(code))?)?;
        d.set_item(
            "converged",
            b.arrivals.iter().map(|a| *a == Arrival::Converged).collect::<Vec<_>>().into_pyarray(py),
        )?;
        d.set_item("strides", b.strides.iter().map(|&s| s as u64).collect::<Vec<_>>().into_pyarray(py))?;
        d.set_item("share", b.share)?;
        d.set_item("fell_share", b.fell_share)?;
        d.set_item("settled_share", b.settled_share)?;
        d.set_item("gait", object(py, &row)?)?;
        return Ok(d);
    }
    let rows: Vec<_> = py.detach(|| Executor::default().map_units(study.gaits.len(), |i| study.basin_of(i, None).0));
    d.set_item("iz", rows.iter().map(|r| r.iz as u64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("ivy", rows.iter().map(|r| r.ivy as u64).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("z", rows.iter().map(|r| r.z).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("vy", rows.iter().map(|r| r.vy).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("gait", rows.iter().map(|r| r.control.is_some()).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item(
        "theta_td",
        rows.iter().map(|r| r.control.map_or(f64::NAN, |u| u.theta_td)).collect::<Vec<_>>().into_pyarray(py),
    )?;
    d.set_item(
        "max_eigenvalue",
        rows.iter().map(|r| r.max_eigenvalue.unwrap_or(f64::NAN)).collect::<Vec<_>>().into_pyarray(py),
    )?;
    d.set_item("share", rows.iter().map(|r| r.share).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("fell_share", rows.iter().map(|r| r.fell_share).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("settled_share", rows.iter().map(|r| r.settled_share).collect::<Vec<_>>().into_pyarray(py))?;
    Ok(d)
}

/// MFPT (see `hoplab.mfpt`): the rows as JSON text, and per row the node arrays.
#[pyfunction]
#[pyo3(signature = (*, k, rtol, z, vy, theta, sigmas, policies, nodes, cells, z_min, z_max, refine, episodes, max_strides, seed, mc_max_mfpt, actions, span=6.0, ground_means=Vec::new(), terrains=Vec::new()))]
#[allow(clippy::too_many_arguments)]
fn mfpt<'py>(
    py: Python<'py>,
    k: f64,
    rtol: f64,
    z: f64,
    vy: f64,
    theta: Option<f64>,
    sigmas: Vec<f64>,
    policies: Vec<String>,
    nodes: usize,
    cells: usize,
    z_min: Option<f64>,
    z_max: Option<f64>,
    refine: bool,
    episodes: usize,
    max_strides: usize,
    seed: u64,
    mc_max_mfpt: f64,
    actions: usize,
    span: f64,
    ground_means: Vec<f64>,
    terrains: Vec<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    use hoplab::study::robustness::{MfptConfig, PolicyKind};
    let policies = policies.iter().map(|p| PolicyKind::parse(p)).collect::<Result<Vec<_>, _>>().map_err(value_error)?;
    let config = MfptConfig {
        kind: None,
        title: None,
        k,
        rtol,
        z,
        vy,
        theta,
        sigmas,
        ground_means,
        terrains,
        policies,
        nodes,
        cells,
        span,
        z_min,
        z_max,
        refine,
        episodes,
        max_strides,
        seed,
        mc_max_mfpt,
        actions,
    };
    config.validate().map_err(value_error)?;
    let report = py.detach(|| config.run(&|_| {})).map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("rows", object(py, &report.rows)?)?;
    d.set_item("energy", report.energy)?;
    d.set_item("theta_fixed", report.theta_fixed)?;
    let curves = PyList::empty(py);
    for c in &report.curves {
        let x = PyDict::new(py);
        x.set_item("sigma", c.sigma)?;
        x.set_item("policy", c.policy.name())?;
        x.set_item("z", c.z.clone().into_pyarray(py))?;
        x.set_item("mfpt", c.mfpt.clone().into_pyarray(py))?;
        x.set_item("qsd", c.qsd.clone().into_pyarray(py))?;
        x.set_item("theta", c.theta.clone().into_pyarray(py))?;
        curves.append(x)?;
    }
    d.set_item("curves", curves)?;
    Ok(d)
}

/// Next indices from Python (int64, flat): a negative one is an error naming its pair.
fn indices(q_map: &[i64]) -> PyResult<Vec<u64>> {
    q_map
        .iter()
        .enumerate()
        .map(|(q, &b)| u64::try_from(b).map_err(|_| value_error(format!("q_map: pair {q} has index {b}, below 0"))))
        .collect()
}

fn reading(on_grid: bool) -> hoplab::analysis::robustness::kernel::NextIndex {
    use hoplab::analysis::robustness::kernel::NextIndex;
    if on_grid {
        NextIndex::Node
    } else {
        NextIndex::Bin
    }
}

/// The kernel of a user's map (see `hoplab.kernel`): flat arrays over pairs and states.
#[pyfunction]
#[pyo3(signature = (q_map, q_fail, s_sizes, q_on_grid, q_m_on_grid))]
fn kernel<'py>(
    py: Python<'py>,
    q_map: PyReadonlyArray1<'py, i64>,
    q_fail: PyReadonlyArray1<'py, bool>,
    s_sizes: Vec<usize>,
    q_on_grid: PyReadonlyArray1<'py, bool>,
    q_m_on_grid: PyReadonlyArray1<'py, bool>,
) -> PyResult<Bound<'py, PyDict>> {
    use hoplab::analysis::robustness::kernel::{kernel, q_measure, StateShape, Successors};
    let shape = StateShape::new(s_sizes).map_err(value_error)?;
    let next = indices(q_map.as_slice()?)?;
    let (fail, on, on_m) = (q_fail.as_slice()?, q_on_grid.as_slice()?, q_m_on_grid.as_slice()?);
    if fail.len() != next.len() || on.len() != next.len() || on_m.len() != next.len() {
        return Err(value_error("q_fail, q_on_grid and q_m_on_grid must have q_map's shape"));
    }
    if next.is_empty() || !next.len().is_multiple_of(shape.n_states()) {
        return Err(value_error(format!(
            "q_map: {} pairs are not a whole number of actions for each of the {} states of s_grid",
            next.len(),
            shape.n_states()
        )));
    }
    let n_actions = next.len() / shape.n_states();
    let (k, q_m) = py
        .detach(|| -> Result<_, ParamError> {
            let succ = Successors::new(&shape, next.iter().copied(), fail, |q| reading(on[q]))?;
            let k = kernel(&succ, n_actions);
            let succ_m = Successors::new(&shape, next.iter().copied(), fail, |q| reading(on_m[q]))?;
            let q_m = q_measure(&succ_m, &k.q_viable, &k.s_measure);
            Ok((k, q_m))
        })
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("q_viable", k.q_viable.into_pyarray(py))?;
    d.set_item("s_viable", k.s_viable.into_pyarray(py))?;
    d.set_item("s_m", k.s_measure.into_pyarray(py))?;
    d.set_item("q_m", q_m.into_pyarray(py))?;
    Ok(d)
}

/// vibly's value iteration (see `hoplab.q_value_iteration`).
#[pyfunction]
#[pyo3(signature = (q_map, s_sizes, rewards, gamma, q_on_grid, q_values, stopping_threshold, max_iter))]
#[allow(clippy::too_many_arguments)]
fn q_value_iteration<'py>(
    py: Python<'py>,
    q_map: PyReadonlyArray1<'py, i64>,
    s_sizes: Vec<usize>,
    rewards: PyReadonlyArray1<'py, f64>,
    gamma: f64,
    q_on_grid: bool,
    q_values: Option<PyReadonlyArray1<'py, f64>>,
    stopping_threshold: f64,
    max_iter: usize,
) -> PyResult<Bound<'py, PyDict>> {
    use hoplab::analysis::robustness::kernel::{q_value_iteration as iterate, StateShape};
    let shape = StateShape::new(s_sizes).map_err(value_error)?;
    let next = indices(q_map.as_slice()?)?;
    let rewards = rewards.as_slice()?;
    let start = q_values.map(|v| v.as_slice().map(|s| s.to_vec())).transpose()?;
    let r = py
        .detach(|| iterate(&shape, &next, reading(q_on_grid), rewards, gamma, start, stopping_threshold, max_iter))
        .map_err(value_error)?;
    let d = PyDict::new(py);
    d.set_item("q_value", r.q_value.into_pyarray(py))?;
    d.set_item("sweeps", r.sweeps)?;
    d.set_item("max_change", r.max_change)?;
    d.set_item("converged", r.converged)?;
    Ok(d)
}

#[pymodule]
fn _hoplab(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(apex_map, m)?)?;
    m.add_function(wrap_pyfunction!(run_into, m)?)?;
    m.add_function(wrap_pyfunction!(paper_value, m)?)?;
    m.add_function(wrap_pyfunction!(stride, m)?)?;
    m.add_function(wrap_pyfunction!(fixed_points, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(stability_map, m)?)?;
    m.add_function(wrap_pyfunction!(defaults, m)?)?;
    m.add_function(wrap_pyfunction!(terrain_height, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_kind, m)?)?;
    m.add_function(wrap_pyfunction!(kinds, m)?)?;
    m.add_function(wrap_pyfunction!(run_monopod, m)?)?;
    m.add_function(wrap_pyfunction!(run_monopod_study, m)?)?;
    m.add_function(wrap_pyfunction!(paper2_fields, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_plan, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_shard, m)?)?;
    m.add_function(wrap_pyfunction!(study::study_run, m)?)?;
    m.add("FALL_CODES", hoplab::models::FallCode::ALL.map(|c| c.as_str()).to_vec())?;
    m.add_function(wrap_pyfunction!(drop_body, m)?)?;
    m.add_function(wrap_pyfunction!(viability, m)?)?;
    m.add_function(wrap_pyfunction!(basins, m)?)?;
    m.add_function(wrap_pyfunction!(mfpt, m)?)?;
    m.add_function(wrap_pyfunction!(kernel, m)?)?;
    m.add_function(wrap_pyfunction!(q_value_iteration, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
