"""hoplab from Python: spring-mass hopping robots, NumPy in and out.

Paper 2 (Hamzacebi & Morgul 2017) is the SLIP family in non-dimensional units: lengths in leg
rest lengths r0, time in sqrt(r0/g), speeds in sqrt(g r0); stiffness k = k_phys r0 / (m g),
damping c = c_phys sqrt(r0/g) / m. Frame: y forward, z up, flat ground at z = 0. The touchdown
angle theta is measured from the vertical, positive when the foot lands ahead of the hip.

Every function checks its arguments like the ``hoplab`` CLI and raises ``ValueError`` naming the
parameter; a fall is a result (``fall_code``), never an exception. Element-wise work runs in
Rust on all cores with the GIL released; results equal the CLI's to the last bit.

Models: "slip", "dissipative-slip", "active-slip", "td-slip", "md-slip".
"""

from __future__ import annotations

import types
from dataclasses import dataclass, field
from typing import Any, List, Optional, Sequence, Union

import numpy as np

from . import _hoplab

# Every experiment's kind, by its variant (``Kind.RoughSweep == "rough-sweep"``): the names live in
# the library's kind table (study/kinds.rs) alone.
Kind = types.SimpleNamespace(**dict(_hoplab.kinds()))

__version__ = _hoplab.__version__
__all__ = [
    "apex_map",
    "Kind",
    "ApexMap",
    "fixed_points",
    "Gait",
    "Gaits",
    "trajectory",
    "stability_map",
    "terrain_height",
    "Model",
    "Step",
    "FALL_CODES",
    "paper_value",
    "run",
    "run_scenario",
    "rough_sweep",
    "deadbeat",
    "drop",
    "viability",
    "Viability",
    "kernel",
    "Kernel",
    "q_value_iteration",
    "ValueIteration",
    "basins",
    "mfpt",
]

_DEFAULTS = _hoplab.defaults()
DEFAULT_K: float = _DEFAULTS["k"]

#: Every fall code (paper 2 strides), as in the CLI's JSON (the library's own list).
FALL_CODES = tuple(_hoplab.FALL_CODES)

ArrayLike = Union[float, Sequence[float], np.ndarray]


def _flat(*arrays: ArrayLike):
    """Broadcasts the arguments against each other; returns their shape and 1-D float64 copies."""
    try:
        b = np.broadcast_arrays(*[np.asarray(a, dtype=np.float64) for a in arrays])
    except ValueError as e:
        raise ValueError(f"z, vy, theta (and alpha, c0, c1) do not broadcast against each other: {e}") from None
    shape = b[0].shape
    return shape, [np.ascontiguousarray(x).ravel() for x in b]


def _int(name: str, v: Any, least: int) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < least:
        raise ValueError(f"{name} = {v!r}: must be a whole number >= {least}")
    return int(v)


def _terrain(terrain: Optional[int]) -> Optional[int]:
    if terrain is None or terrain == "flat":
        return None
    return _int("terrain", terrain, 0)


@dataclass
class ApexMap:
    """The result of :func:`apex_map`; arrays have the broadcast shape of the inputs.

    ``z``, ``vy``: the apex after the last completed stride (NaN where the run fell);
    ``strides_completed``: strides that reached their apex; ``fall_code``: "" where the run did
    not fall, else one of :data:`FALL_CODES`; ``touchdown``, ``liftoff``: the last stride's leg
    events, each a dict of arrays ``t, y, z, ydot, zdot, r, theta, rdot, thetadot`` (NaN where
    the stride did not get there)."""

    z: np.ndarray
    vy: np.ndarray
    strides_completed: np.ndarray
    fall_code: np.ndarray
    touchdown: dict = field(repr=False)
    liftoff: dict = field(repr=False)

    @property
    def fell(self) -> np.ndarray:
        """Boolean array: where the run fell."""
        return self.fall_code != ""


def apex_map(
    model: str,
    z: ArrayLike,
    vy: ArrayLike,
    theta: ArrayLike,
    *,
    k: float = DEFAULT_K,
    c: Optional[float] = None,
    alpha: ArrayLike = 0.0,
    c0: ArrayLike = 0.0,
    c1: ArrayLike = 0.0,
    strides: int = 1,
    rtol: Optional[float] = None,
    terrain: Optional[int] = None,
) -> ApexMap:
    """The apex-to-apex return map (paper 2, eqs. 28-32) applied ``strides`` times.

    Parameters
    ----------
    model : "slip", "dissipative-slip", "active-slip", "td-slip" or "md-slip".
    z, vy : apex height above the datum [r0] and forward speed [sqrt(g r0)]; floats or arrays.
    theta : touchdown angle [rad] from the vertical, positive with the foot ahead of the hip.
    k, c : leg stiffness and damping (Table 1); ``c=None`` is 0 for slip and active-slip, 0.96
        otherwise (paper 2).
    alpha : TD-SLIP hip-torque parameter (eq. 10); c0, c1: MD-SLIP control parameters (eqs. 13, 20).
    strides : how many times the map is applied (a fall stops the element's run).
    rtol : integration tolerance (rtol = atol; default 1e-12, the CLI's).
    terrain : None (flat) or paper 2's terrain 1-7 (Table 3).

    All of z, vy, theta, alpha, c0, c1 broadcast against each other (NumPy rules).
    """
    shape, (zz, vv, tt, aa, b0, b1) = _flat(z, vy, theta, alpha, c0, c1)
    r = _hoplab.apex_map(
        model,
        zz,
        vv,
        tt,
        aa,
        b0,
        b1,
        k=float(k),
        c=None if c is None else float(c),
        strides=_int("strides", strides, 1),
        rtol=None if rtol is None else float(rtol),
        terrain_id=_terrain(terrain),
    )
    ev = lambda d: {key: v.reshape(shape) for key, v in d.items()}  # noqa: E731
    return ApexMap(
        z=r["z"].reshape(shape),
        vy=r["vy"].reshape(shape),
        strides_completed=r["strides_completed"].reshape(shape),
        fall_code=np.asarray(r["fall_code"], dtype=object).reshape(shape),
        touchdown=ev(r["touchdown"]),
        liftoff=ev(r["liftoff"]),
    )


@dataclass
class Gait:
    """A periodic gait (a fixed point of the apex map, eq. 37) and its stability.

    ``theta`` [rad], ``alpha`` (TD-SLIP), ``c0``, ``c1`` (MD-SLIP; None for the other models);
    ``eigenvalues`` (complex, the apex map's Jacobian's); ``jacobian`` (2x2, d(z1, vy1)/d(z0, vy0),
    exact from the variational equations, or finite differences when :func:`fixed_points` is given
    a ``step``; ``jacobian_method`` says which); ``stable``: every non-trivial eigenvalue inside
    the unit circle (the trivial 1 of a gait family, index ``trivial_eigenvalue``, aside)."""

    theta: float
    alpha: Optional[float]
    c0: Optional[float]
    c1: Optional[float]
    eigenvalues: np.ndarray
    jacobian: np.ndarray
    jacobian_method: str
    stable: bool
    trivial_eigenvalue: Optional[int]
    max_abs_eigenvalue: float
    residual: float
    stance_time: float
    theta_lo: float


class Gaits(list):
    """The gaits :func:`fixed_points` found (a list); ``reason`` says why it is empty, if it is."""

    reason: Optional[str] = None


def fixed_points(
    model: str,
    z: float,
    vy: float,
    *,
    k: float = DEFAULT_K,
    c: Optional[float] = None,
    theta: Optional[float] = None,
    rtol: Optional[float] = None,
    step: Optional[float] = None,
) -> Gaits:
    """Periodic gaits through the apex (z, vy) (paper 2, eq. 37), each with its eigenvalues.

    The unknowns are the model's: theta (slip), (theta, alpha) (td-slip), theta of the symmetric
    gait (md-slip); with ``theta`` given, md-slip solves (c0, c1) instead. The dissipative and the
    active SLIP have no isolated gait: the list is empty with its ``reason``. ``step`` computes
    the Jacobian by forward differences with that step (eq. 39, the paper's 1e-5) instead of the
    exact variational Jacobian.
    """
    gaits, reason = _hoplab.fixed_points(
        model,
        float(z),
        float(vy),
        k=float(k),
        c=None if c is None else float(c),
        theta=None if theta is None else float(theta),
        rtol=None if rtol is None else float(rtol),
        step=None if step is None else float(step),
    )
    out = Gaits(
        Gait(
            theta=g["theta"],
            alpha=g["alpha"],
            c0=g["c0"],
            c1=g["c1"],
            eigenvalues=np.array([complex(re, im) for re, im in g["eigenvalues"]]),
            jacobian=np.array(g["jacobian"]),
            jacobian_method=g["jacobian_method"],
            stable=g["stable"],
            trivial_eigenvalue=g["trivial_eigenvalue"],
            max_abs_eigenvalue=g["max_abs_eigenvalue"],
            residual=g["residual"],
            stance_time=g["stance_time"],
            theta_lo=g["theta_lo"],
        )
        for g in gaits
    )
    out.reason = reason
    return out


def _frame(columns: dict, as_dataframe: Optional[bool]):
    if as_dataframe is False:
        return columns
    try:
        import pandas as pd
    except ImportError:
        if as_dataframe:
            raise
        return columns
    return pd.DataFrame(columns)


def trajectory(
    model: str,
    z: float,
    vy: float,
    theta: float,
    *,
    k: float = DEFAULT_K,
    c: Optional[float] = None,
    alpha: float = 0.0,
    c0: float = 0.0,
    c1: float = 0.0,
    strides: int = 1,
    dt: float = 0.01,
    rtol: Optional[float] = None,
    terrain: Optional[int] = None,
    as_dataframe: Optional[bool] = None,
):
    """Sampled strides from the apex (z, vy): every ``dt`` [sqrt(r0/g)] in flight and stance.

    Columns: ``stride``, ``phase`` ("flight" or "stance"), ``t``, ``y``, ``z``, ``ydot``,
    ``zdot``, and the leg's ``r``, ``theta`` (NaN in flight), hip ``torque`` and actuator
    displacement ``dr_act``. A pandas DataFrame when pandas is installed (``as_dataframe=False``
    for a dict of arrays); ``.attrs["fall_code"]`` (DataFrame) or ``["fall_code"]`` (dict) says
    whether and how the last stride fell.
    """
    cols, fall = _hoplab.trajectory(
        model,
        float(z),
        float(vy),
        float(theta),
        float(alpha),
        float(c0),
        float(c1),
        k=float(k),
        c=None if c is None else float(c),
        strides=_int("strides", strides, 1),
        dt=float(dt),
        rtol=None if rtol is None else float(rtol),
        terrain_id=_terrain(terrain),
    )
    cols["phase"] = np.asarray(cols["phase"], dtype=object)
    out = _frame(cols, as_dataframe)
    if isinstance(out, dict):
        out["fall_code"] = fall or ""
    else:
        out.attrs["fall_code"] = fall or ""
    return out


def stability_map(
    model: str,
    *,
    k: float = DEFAULT_K,
    c: Optional[float] = None,
    grid: Sequence[int] = (100, 100),
    z_range: Optional[Sequence[float]] = None,
    vy_range: Optional[Sequence[float]] = None,
    rtol: Optional[float] = None,
    as_dataframe: Optional[bool] = None,
):
    """Paper 2, Figs. 5-7: on every cell of an apex grid (``grid`` = (n_z, n_vy) points over
    ``z_range`` = [1, 2] and ``vy_range`` = [0, 3.2] by default), the preferred periodic gait
    (the stable one with the smallest eigenvalue magnitude, else the least unstable) and its
    verdict. Columns ``iz, ivy, z, vy, n_gaits, stable, theta_td, alpha, c0, c1,
    max_abs_eigenvalue, residual, reason``."""
    zmin, zmax, vmin, vmax = _DEFAULTS["grid"]
    if z_range is not None:
        zmin, zmax = map(float, z_range)
    if vy_range is not None:
        vmin, vmax = map(float, vy_range)
    if len(grid) != 2:
        raise ValueError(f"grid = {grid!r}: give (n_z, n_vy)")
    cols = _hoplab.stability_map(
        model,
        k=float(k),
        c=None if c is None else float(c),
        nz=_int("grid[0]", grid[0], 1),
        nvy=_int("grid[1]", grid[1], 1),
        z_min=zmin,
        z_max=zmax,
        vy_min=vmin,
        vy_max=vmax,
        rtol=None if rtol is None else float(rtol),
    )
    cols["reason"] = np.asarray(cols["reason"], dtype=object)
    return _frame(cols, as_dataframe)


def _rows_frame(rows: list, as_dataframe: Optional[bool]):
    cols = {k: [r[k] for r in rows] for k in (rows[0] if rows else {})}
    return _frame(cols, as_dataframe)


def _sweep_config(models, terrains, grid, **fields) -> dict:
    models = [models] if isinstance(models, str) else list(models)
    terrains = [terrains] if isinstance(terrains, int) else list(terrains)
    if len(grid) != 2:
        raise ValueError(f"grid = {grid!r}: give (n_z, n_vy)")
    config = dict(
        models=models,
        terrains=[_int("terrains", t, 1) for t in terrains],
        grid=[_int("grid[0]", grid[0], 1), _int("grid[1]", grid[1], 1)],
        **fields,
    )
    return config


def _progress_bar(progress, total: int, label: str):
    """A tqdm bar when asked (or, by default, when tqdm is installed), else None."""
    if progress is False or total == 0:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise
        return None
    return tqdm(total=total, desc=label, unit="initial conditions")


def _run_shard(kind: str, config: str, index: int, count: int, skip: list) -> dict:
    """One shard of a study, run where an executor puts it (a process, a Dask worker)."""
    return _hoplab.study_shard(kind, config, index, count, skip)


def _workers(executor) -> int:
    for attr in ("_max_workers", "_processes"):
        n = getattr(executor, attr, None)
        if isinstance(n, int) and n > 0:
            return n
    info = getattr(executor, "scheduler_info", None)  # a dask.distributed.Client
    if callable(info):
        n = len(info().get("workers", {}))
        if n > 0:
            return n
    return 2


def _study(kind: str, config: dict, *, out, shard, threads, executor, shards, progress, as_dataframe, _stop_after_chunks):
    """Runs a sweep study on the library's executor: in ``out`` (resumable; the CLI's files), in
    memory, or as shards on ``executor`` whose chunks merge here bit-identically."""
    import json

    text = json.dumps(config)
    out = None if out is None else str(out)
    units, n_chunks, present = _hoplab.study_plan(kind, text, out)
    chunks = None
    if executor is not None:
        if shard is not None:
            raise ValueError("shard and executor: give one (the executor runs every shard)")
        n = _int("shards", shards, 1) if shards is not None else _workers(executor)
        futures = [executor.submit(_run_shard, kind, text, i, n, present) for i in range(n)]
        chunks = {}
        for f in futures:
            chunks.update(f.result())
    todo = units if executor is not None else units * (n_chunks - len(present)) // max(n_chunks, 1)
    call = progress if callable(progress) else None
    bar = None if call is not None or executor is not None else _progress_bar(progress, todo, kind)
    last = [0]

    def tick(done: int):
        if call is not None:
            call(done, todo)
        elif bar is not None and done > last[0]:
            bar.update(done - last[0])
            last[0] = done

    try:
        r = _hoplab.study_run(
            kind,
            text,
            out=out,
            chunks=chunks,
            shard=None if shard is None else (_int("shard[0]", shard[0], 0), _int("shard[1]", shard[1], 1)),
            threads=None if threads is None else _int("threads", threads, 1),
            progress=tick if bar is not None or call is not None else None,
            stop_after_chunks=_stop_after_chunks,
        )
    finally:
        if bar is not None:
            bar.close()
    if r is None:
        return None
    return _frame(r["columns"], as_dataframe), r["summary"]


def rough_sweep(
    models: Union[str, Sequence[str]] = ("slip", "td-slip", "md-slip"),
    terrains: Union[int, Sequence[int]] = range(1, 8),
    *,
    grid: Sequence[int] = (100, 100),
    steps: int = 1000,
    flat_steps: Optional[int] = None,
    k: float = DEFAULT_K,
    c: float = 0.96,
    rtol: float = 1e-10,
    perturb: float = 1e-6,
    perturb_on: str = "flat",
    md_gait: str = "symmetric",
    td_precision: float = 0.0,
    rest_from: str = "datum",
    terrain_profiles: Sequence[dict] = (),
    ensemble: int = 0,
    seed: int = 1,
    chunk: int = 50,
    out=None,
    shard: Optional[Sequence[int]] = None,
    threads: Optional[int] = None,
    executor=None,
    shards: Optional[int] = None,
    progress: Optional[bool] = None,
    as_dataframe: Optional[bool] = None,
    _stop_after_chunks: Optional[int] = None,
):
    """Paper 2, Tables 4-6, exactly as ``hoplab rough-sweep`` (the same library config): every
    initial apex of the grid (z_a in [1.01, 2], ydot_a in [0.032, 3.2]) runs ``steps`` strides
    on each terrain with its flat-ground gait's control held fixed, then ``flat_steps`` (default
    ``steps``) on flat ground; ``perturb`` is the +-eps of the robust verdict's four extra runs
    (0: none), run on flat ground only (``perturb_on="flat"``, where the plain run starts on a
    fixed point of its own map), also on rough ground for gaits of a neutral family
    (``"family"``: the conservative SLIP and the symmetric MD-SLIP) or on every terrain
    (``"all"``); ``ensemble`` terrains per paper terrain are drawn with ``seed``. The conservative SLIP runs with c = 0, the others with
    ``c``; MD-SLIP holds its symmetric gait (``md_gait="symmetric"``, C0 = C1 = 0) or eq. 43's
    (``"optimal"``); ``td_precision`` rounds each TD-SLIP gait's (theta_td, alpha) to that
    precision (0: as solved); ``rest_from="ground"`` measures the rest-length rule's apex height from the
    ground below the apex instead of the datum; ``terrain_profiles`` (a list of profile dicts, as
    ``hoplab terrain --save`` writes them) run as terrains 8, 9, ....

    Running it: ``out=DIR`` writes rough-sweep.csv, tables.md and summary.json there (the CLI's
    bytes) and keeps every finished chunk, so a call stopped part way (Ctrl-C) and called again
    with the same ``out`` continues where it stopped; ``shard=(i, n)`` computes only chunks
    k = i mod n (merge by calling again without it); ``executor=`` (any
    ``concurrent.futures.Executor``, a ``dask.distributed.Client``, ...) runs ``shards`` shards
    there (default: its worker count) and merges their chunks here, bit-identically to the
    in-process run; ``threads`` sets the cores used in this process; ``progress`` shows a tqdm
    bar (default: when tqdm is installed; False: none) or is called as ``progress(done, total)``
    about ten times a second (an exception it raises stops the sweep, as Ctrl-C does: finished
    chunks are kept in ``out``).

    Returns ``(rows, summary)``: one row per model, cell and terrain (the columns of
    rough-sweep.csv, docs/data.md; a DataFrame when pandas is installed, else a dict of NumPy
    arrays) and the summary of ``--json`` (``fail_pct``, ``fail_after_flat_pct``,
    ``returned_pct``, ``periodic_pct``, ... by model and terrain); None while chunks are missing
    (a shard's part done)."""
    config = _sweep_config(
        models,
        terrains,
        grid,
        steps=_int("steps", steps, 1),
        flat_steps=None if flat_steps is None else _int("flat_steps", flat_steps, 1),
        k=float(k),
        c=float(c),
        rtol=float(rtol),
        perturb=float(perturb),
        perturb_on=str(perturb_on),
        md_gait=str(md_gait),
        td_precision=float(td_precision),
        rest_from=str(rest_from),
        terrain_profiles=[dict(p) for p in terrain_profiles],
        ensemble=_int("ensemble", ensemble, 0),
        seed=_int("seed", seed, 0),
        chunk=_int("chunk", chunk, 1),
    )
    return _study(Kind.RoughSweep, config, out=out, shard=shard, threads=threads, executor=executor, shards=shards,
                  progress=progress, as_dataframe=as_dataframe, _stop_after_chunks=_stop_after_chunks)


def deadbeat(
    models: Union[str, Sequence[str]] = ("slip", "td-slip", "md-slip"),
    terrains: Union[int, Sequence[int]] = range(2, 8),
    *,
    grid: Sequence[int] = (100, 100),
    steps: int = 1000,
    k: float = DEFAULT_K,
    c: float = 0.96,
    rtol: float = 1e-10,
    desired: Union[str, Sequence[float]] = "initial",
    md_gait: str = "symmetric",
    td_precision: float = 0.0,
    apex_height: str = "datum",
    terrain_profiles: Sequence[dict] = (),
    ensemble: int = 0,
    seed: int = 1,
    chunk: int = 50,
    out=None,
    shard: Optional[Sequence[int]] = None,
    threads: Optional[int] = None,
    executor=None,
    shards: Optional[int] = None,
    progress: Optional[bool] = None,
    as_dataframe: Optional[bool] = None,
    _stop_after_chunks: Optional[int] = None,
):
    """Paper 2, Table 7, exactly as ``hoplab deadbeat``: every apex of the grid is the desired
    apex of a closed-loop run of ``steps`` strides on each terrain under the deadbeat controller
    (the inverse flat-ground apex map at every apex); ``desired=(z, vy)`` makes every run track
    that one apex instead; ``md_gait``, ``td_precision`` (here it rounds the first stride's
    control only: the controller solves the later ones) and ``terrain_profiles`` as in
    :func:`rough_sweep`;
    ``apex_height="ground"`` makes the controller terrain-aware (its state and target apex
    heights above the ground below, and Table 7's main entries with them). ``out``, ``shard``,
    ``executor``, ``threads`` and ``progress`` as in :func:`rough_sweep`. Returns ``(rows, summary)``: the columns of deadbeat.csv and the
    ``--json`` summary (``p_z``, ``p_ydot``, ``p_a`` as ``{mean, std}``, ``runs``, ``falls``,
    ``no_gait`` by model and terrain); None while chunks are missing."""
    if not isinstance(desired, str):
        z, vy = (float(v) for v in desired)
        desired = f"{z!r},{vy!r}"
    config = _sweep_config(
        models,
        terrains,
        grid,
        steps=_int("steps", steps, 1),
        k=float(k),
        c=float(c),
        rtol=float(rtol),
        desired=desired,
        md_gait=str(md_gait),
        td_precision=float(td_precision),
        apex_height=str(apex_height),
        terrain_profiles=[dict(p) for p in terrain_profiles],
        ensemble=_int("ensemble", ensemble, 0),
        seed=_int("seed", seed, 0),
        chunk=_int("chunk", chunk, 1),
    )
    return _study(Kind.Deadbeat, config, out=out, shard=shard, threads=threads, executor=executor, shards=shards,
                  progress=progress, as_dataframe=as_dataframe, _stop_after_chunks=_stop_after_chunks)


def _grid(name: str, v) -> Optional[np.ndarray]:
    if v is None:
        return None
    a = np.ascontiguousarray(np.atleast_1d(np.asarray(v, dtype=np.float64)))
    if a.ndim != 1:
        raise ValueError(f"{name}: give a 1-D grid of values")
    return a


@dataclass
class Viability:
    """A viability study's answer, arrays shaped ``states + actions`` (vibly's layout):
    ``q_fail`` (Q_F), ``q_viable`` (Q_V), ``q_map`` (next-state bin as ``np.digitize`` numbers
    it, raveled over bins of n + 1 per state axis; 0 where failed), ``q_measure`` (Q_M),
    ``next_state`` (``states + actions + (state dims,)``, NaN where failed); per state
    ``s_viable`` (S_V) and ``s_measure`` (S_M); ``summary`` (shares of Q_F, Q_V, S_V)."""

    q_fail: np.ndarray
    q_viable: np.ndarray
    q_map: np.ndarray
    q_measure: np.ndarray
    next_state: np.ndarray
    s_viable: np.ndarray
    s_measure: np.ndarray
    state_names: List[str]
    action_names: List[str]
    summary: dict


def viability(
    model: str,
    *,
    k: float = DEFAULT_K,
    c: Optional[float] = None,
    energy: Optional[float] = None,
    s_grid=None,
    z_grid=None,
    vy_grid=None,
    theta_grid=None,
    alpha_grid=None,
    c0_grid=None,
    c1_grid=None,
    rtol: Optional[float] = None,
) -> Viability:
    """Viability of the apex map over a state x action grid, with vibly's definitions (Heim &
    Sproewitz 2019): the transition map, the failure set Q_F, the viable set Q_V and kernel S_V
    (a pair stays viable only if every grid corner around its next state's bin is in S_V), and
    the measure S_M (the share of viable actions per state) with its map back Q_M.

    States: ``energy`` and ``s_grid`` (vibly's normalised apex height s = z / (z + ydot^2/2) at a
    fixed non-dimensional energy; the conservative ``"slip"`` only), or ``z_grid`` and
    ``vy_grid`` (apex height and speed, any model). Actions: ``theta_grid`` (touchdown angle
    [rad]), and ``alpha_grid`` (TD-SLIP), ``c0_grid``/``c1_grid`` (MD-SLIP); parameters without a
    grid are 0. vibly's SLIP regression set-up is
    ``viability("slip", k=8200/(80*9.81), energy=0.85+5.5**2/(2*9.81),
    s_grid=np.linspace(0.1, 1, 181)[:-1], theta_grid=np.radians(np.linspace(-10, 70, 161)))``.
    Runs on all cores with the GIL released; results do not depend on the thread count."""
    if theta_grid is None:
        raise ValueError("theta_grid: give the touchdown angles [rad]")
    d = _hoplab.viability(
        model,
        k=float(k),
        c=None if c is None else float(c),
        rtol=None if rtol is None else float(rtol),
        energy=None if energy is None else float(energy),
        s_grid=_grid("s_grid", s_grid),
        z_grid=_grid("z_grid", z_grid),
        vy_grid=_grid("vy_grid", vy_grid),
        theta_grid=_grid("theta_grid", theta_grid),
        alpha_grid=_grid("alpha_grid", alpha_grid),
        c0_grid=_grid("c0_grid", c0_grid),
        c1_grid=_grid("c1_grid", c1_grid),
    )
    shape = tuple(d["state_shape"]) + tuple(d["action_shape"])
    return Viability(
        q_fail=d["q_fail"].reshape(shape),
        q_viable=d["q_viable"].reshape(shape),
        q_map=d["q_map"].reshape(shape),
        q_measure=d["q_measure"].reshape(shape),
        next_state=d["next_state"].reshape(shape + (len(d["state_shape"]),)),
        s_viable=d["s_viable"].reshape(tuple(d["state_shape"])),
        s_measure=d["s_measure"].reshape(tuple(d["state_shape"])),
        state_names=list(d["state_names"]),
        action_names=list(d["action_names"]),
        summary=d["summary"],
    )


@dataclass
class Kernel:
    """The viability kernel of a user's transition map (``hoplab.kernel``), shaped as vibly's:
    ``q_viable`` (Q_V) and ``q_m`` (Q_M) as ``q_map``; ``s_viable`` (S_V) and ``s_m`` (S_M) as the
    state grid."""

    q_viable: np.ndarray
    s_viable: np.ndarray
    s_m: np.ndarray
    q_m: np.ndarray


def _state_sizes(s_grid) -> tuple:
    """The state grid's shape from vibly's ``grids["states"]`` (a tuple of 1-D grids) or one
    1-D grid."""
    if isinstance(s_grid, np.ndarray) and s_grid.ndim == 1:
        s_grid = (s_grid,)
    sizes = tuple(int(np.size(g)) for g in s_grid)
    if not sizes:
        raise ValueError("s_grid: give the state grids, e.g. (s_grid_0, s_grid_1)")
    return sizes


def _index_map(q_map, sizes) -> np.ndarray:
    q = np.asarray(q_map)
    if not np.issubdtype(q.dtype, np.integer):
        raise ValueError(f"q_map: give integer next-state indices (vibly's Q_map), got dtype {q.dtype}")
    if q.shape[: len(sizes)] != sizes or q.ndim == len(sizes):
        raise ValueError(f"q_map: shape {q.shape} must be the state grid's {sizes} followed by the action axes")
    return q


def _on_grid(name: str, v, shape) -> np.ndarray:
    """None or True: every next index is a grid node; False: every one a bin; or one bool per pair."""
    if v is None or v is True:
        return np.ones(int(np.prod(shape)), dtype=bool)
    if v is False:
        return np.zeros(int(np.prod(shape)), dtype=bool)
    a = np.asarray(v, dtype=bool)
    if a.shape != tuple(shape):
        raise ValueError(f"{name}: shape {a.shape} must be q_map's {tuple(shape)}")
    return np.ascontiguousarray(a.ravel())


def kernel(q_map, q_fail, s_grid, q_on_grid=None, q_m_on_grid=False) -> Kernel:
    """The viability kernel of any transition map in vibly's form (Heim & Sproewitz 2019), by a
    worklist that reaches the fixed point of vibly's ``compute_QV`` sweeps in one pass.

    ``q_map``: vibly's ``Q_map``, integer next-state indices shaped states + actions; ``q_fail``:
    ``Q_F``; ``s_grid``: ``grids["states"]`` (only the sizes are used). How an index reads is
    ``q_on_grid``: None or True (the default) a flat grid node, as vibly's ``bin_mode="nearest"``
    stores it (``compute_QV`` with ``Q_on_grid`` all true); False an ``np.digitize`` bin over
    n + 1 per axis whose grid corners must all be viable (vibly's default ``bin_mode="bin"``); or
    one bool per pair (vibly's ``check_grid`` output). ``q_m_on_grid`` reads the indices the same
    way for Q_M only; its default False is vibly's ``map_S2Q`` as its scripts call it (no
    ``Q_on_grid``): S_M averaged over the corners of the index read as a bin, which for a
    nearest-binned map is the bin whose upper corner is the next node.

    Returns ``Kernel(q_viable, s_viable, s_m, q_m)``: S_V is the states with a viable action, S_M
    their share of viable actions (``project_Q2S(Q_V, np.mean)``)."""
    sizes = _state_sizes(s_grid)
    q = _index_map(q_map, sizes)
    f = np.asarray(q_fail, dtype=bool)
    if f.shape != q.shape:
        raise ValueError(f"q_fail: shape {f.shape} must be q_map's {q.shape}")
    d = _hoplab.kernel(
        np.ascontiguousarray(q.ravel(), dtype=np.int64),
        np.ascontiguousarray(f.ravel()),
        list(sizes),
        _on_grid("q_on_grid", q_on_grid, q.shape),
        _on_grid("q_m_on_grid", q_m_on_grid, q.shape),
    )
    return Kernel(
        q_viable=d["q_viable"].reshape(q.shape),
        s_viable=d["s_viable"].reshape(sizes),
        s_m=d["s_m"].reshape(sizes),
        q_m=d["q_m"].reshape(q.shape),
    )


@dataclass
class ValueIteration:
    """``hoplab.q_value_iteration``'s answer: ``q_value`` shaped as ``q_map``, the ``sweeps`` made,
    the last sweep's ``max_change`` and whether it fell below the threshold (``converged``)."""

    q_value: np.ndarray
    sweeps: int
    max_change: float
    converged: bool


def q_value_iteration(
    q_map,
    s_grid,
    rewards,
    gamma: float,
    q_on_grid: bool = True,
    q_values=None,
    stopping_threshold: float = 1e-5,
    max_iter: int = 1000,
) -> ValueIteration:
    """Discounted value iteration over a transition map as vibly's ``control.Q_value_iteration``
    computes it: Q(s, a) = R(s, a) + gamma V(next), V(s) = max_a Q(s, a), sweeping until the
    largest change of a sweep is below ``stopping_threshold`` (at most ``max_iter`` sweeps). Every
    pair is iterated, failed ones at their stored index, as vibly does.

    ``rewards``: R, shaped as ``q_map`` (vibly sums its reward functions over each pair's grid
    state and action; evaluate them into this array). ``q_on_grid`` True (vibly's ``Q_on_grid``
    given): indices are grid nodes, V taken at the sweep's start; False (vibly's None): indices
    are bins, V the mean over the bin's corners, read as the sweep updates them. ``q_values``:
    a start (vibly's warm start)."""
    sizes = _state_sizes(s_grid)
    q = _index_map(q_map, sizes)
    r = np.asarray(rewards, dtype=np.float64)
    if r.shape != q.shape:
        raise ValueError(f"rewards: shape {r.shape} must be q_map's {q.shape}")
    start = None
    if q_values is not None:
        start = np.asarray(q_values, dtype=np.float64)
        if start.shape != q.shape:
            raise ValueError(f"q_values: shape {start.shape} must be q_map's {q.shape}")
        start = np.ascontiguousarray(start.ravel())
    if not isinstance(q_on_grid, (bool, np.bool_)):
        raise ValueError("q_on_grid: give True (next indices are grid nodes) or False (bins)")
    d = _hoplab.q_value_iteration(
        np.ascontiguousarray(q.ravel(), dtype=np.int64),
        list(sizes),
        np.ascontiguousarray(r.ravel()),
        float(gamma),
        bool(q_on_grid),
        start,
        float(stopping_threshold),
        _int("max_iter", max_iter, 1),
    )
    return ValueIteration(
        q_value=d["q_value"].reshape(q.shape),
        sweeps=int(d["sweeps"]),
        max_change=float(d["max_change"]),
        converged=bool(d["converged"]),
    )


def basins(
    model: str,
    *,
    z: Optional[float] = None,
    vy: Optional[float] = None,
    cells: Optional[Sequence[int]] = None,
    states_z=None,
    states_vy=None,
    states_s=None,
    strides: int = 100,
    tolerance: float = 1e-4,
    k: float = DEFAULT_K,
    c: Optional[float] = None,
    rtol: Optional[float] = None,
    as_dataframe: Optional[bool] = None,
):
    """Basins of attraction under a gait's fixed control, as ``hoplab basins``. With ``z``,
    ``vy``: the flat-ground gait through that apex, and for every initial state (``states_z`` x
    ``states_vy`` for td-slip and md-slip, default 10 x 10 over the paper's apex domain;
    ``states_s``, normalised heights at the gait's energy, for slip) where its run of ``strides``
    strides went (``arrival``: converged within ``tolerance`` of the gait's apex, elsewhere, fell);
    returns a dict with those arrays and ``share``. With ``cells`` = (n_z, n_vy): every cell's gait
    of the Fig. 6/7 grid and its basin ``share`` (a DataFrame when pandas is installed)."""
    d = _hoplab.basins(
        model,
        k=float(k),
        c=None if c is None else float(c),
        rtol=None if rtol is None else float(rtol),
        z=None if z is None else float(z),
        vy=None if vy is None else float(vy),
        cells=None if cells is None else (_int("cells[0]", cells[0], 1), _int("cells[1]", cells[1], 1)),
        states_z=_grid("states_z", states_z),
        states_vy=_grid("states_vy", states_vy),
        states_s=_grid("states_s", states_s),
        strides=_int("strides", strides, 1),
        tolerance=float(tolerance),
    )
    if cells is None:
        d["arrival"] = np.asarray(d["arrival"], dtype=object)
        return d
    return _frame(d, as_dataframe)


def mfpt(
    *,
    z: float = 1.02,
    vy: float = 2.3,
    theta: Optional[float] = None,
    sigmas: Sequence[float] = (0.035, 0.04, 0.06),
    policies: Sequence[str] = ("fixed", "deadbeat"),
    nodes: int = 1000,
    cells: int = 200,
    z_min: Optional[float] = None,
    z_max: Optional[float] = None,
    refine: bool = False,
    episodes: int = 10_000,
    max_strides: int = 100_000,
    seed: int = 1,
    mc_max_mfpt: float = 2000.0,
    actions: int = 41,
    span: float = 6.0,
    ground_means: Optional[Sequence[float]] = None,
    terrains: Optional[Sequence[int]] = None,
    k: float = DEFAULT_K,
    rtol: float = 1e-10,
):
    """Metastability of the conservative SLIP on ground whose height is drawn per stride from
    N(mean, sigma^2) (``ground_means``, one per sigma, default 0; or ``terrains``, paper 2's 2-7,
    each Table 3's mean and standard deviation, replacing ``sigmas``), as ``hoplab mfpt``: for every sigma and policy (``"fixed"`` touchdown angle,
    paper 2's ``"deadbeat"`` controller, the MFPT-``"optimal"`` table by value iteration,
    vibly's ``"safest"`` action: largest Q_M on the flat-ground map) the
    Markov chain over the apex height's mesh gives the mean first-passage time to a fall from the
    start apex (``mfpt``), ``lambda2`` and the quasi-stationary distribution; a seeded Monte Carlo
    of ``episodes`` runs is beside it. ``span``: the ground cells cover +-span sigma, each tail
    beyond resolved to its first failing height. Returns ``(rows, curves)``: a list of dicts (one
    per sigma and policy; the optimal policy's with its ``sweeps``) and per row the node arrays
    ``z``, ``mfpt``, ``qsd``, ``theta``."""
    d = _hoplab.mfpt(
        k=float(k),
        rtol=float(rtol),
        z=float(z),
        vy=float(vy),
        theta=None if theta is None else float(theta),
        sigmas=[float(s) for s in sigmas],
        policies=[policies] if isinstance(policies, str) else list(policies),
        nodes=_int("nodes", nodes, 3),
        cells=_int("cells", cells, 4),
        z_min=None if z_min is None else float(z_min),
        z_max=None if z_max is None else float(z_max),
        refine=bool(refine),
        episodes=_int("episodes", episodes, 0),
        max_strides=_int("max_strides", max_strides, 1),
        seed=_int("seed", seed, 0),
        mc_max_mfpt=float(mc_max_mfpt),
        actions=_int("actions", actions, 2),
        span=float(span),
        ground_means=[] if ground_means is None else [float(m) for m in ground_means],
        terrains=[] if terrains is None else [_int("terrains", t, 2) for t in terrains],
    )
    return d["rows"], d["curves"]


def drop(
    ball: Optional[float] = None,
    *,
    upper: Optional[float] = None,
    lower: Optional[float] = None,
    height: float = 0.5,
    ground: str = "viscoplastic",
    kg: float = 8e4,
    ca: float = 0.2,
    n: float = 1.5,
    lambda_: float = 1.0,
    a: Optional[float] = None,
    beta: float = 1.0,
    bg: float = 100.0,
    k: float = 12_000.0,
    length: float = 0.30,
    leg_damping: float = 3.0,
    gravity: float = 9.81,
    rtol: float = 1e-12,
    dt: float = 0.0,
    as_dataframe: Optional[bool] = None,
):
    """Paper 1, Sect. 3, SI units, as ``hoplab drop``: a ball of mass ``ball`` [kg] (Fig. 4) or the
    two-body system ``upper`` on ``lower`` [kg] with leg stiffness ``k`` [N/m], rest length
    ``length`` [m] and damping ``leg_damping`` [N s/m] (Figs. 5-6), dropped from ``height`` [m]
    onto ``ground``: "viscoplastic" (k_g = ``kg`` [N/m^n], c_a = ``ca`` [s/m], exponent ``n``;
    lambda_r = ``lambda_`` fixed, or the growth law of ``a``, ``beta``), "hunt-crossley" or
    "kelvin-voigt" (damping ``bg`` [N s/m]).

    Returns ``(outcome, samples)``: the outcome dict (max and residual depth [m], max force [N],
    energy absorbed [J], rebound speed [m/s], recompressions, rebounds, energy balance error, ...)
    and, with ``dt`` > 0 [s], the impact sampled every ``dt`` (t, depth, velocity, force) as a
    DataFrame (or dict of lists)."""
    outcome, samples = _hoplab.drop(
        ball=None if ball is None else float(ball),
        upper=None if upper is None else float(upper),
        lower=None if lower is None else float(lower),
        height=float(height),
        ground=str(ground),
        kg=float(kg),
        ca=float(ca),
        n=float(n),
        lambda_=float(lambda_),
        a=None if a is None else float(a),
        beta=float(beta),
        bg=float(bg),
        k=float(k),
        length=float(length),
        leg_damping=float(leg_damping),
        gravity=float(gravity),
        rtol=float(rtol),
        dt=float(dt),
    )
    out = dict(outcome)
    out.pop("samples", None)
    return out, _rows_frame(samples, as_dataframe)


def terrain_height(terrain: int, y: ArrayLike) -> np.ndarray:
    """Height of paper 2's terrain 1-7 (Table 3) at horizontal positions ``y`` [r0]."""
    a = np.asarray(y, dtype=np.float64)
    return _hoplab.terrain_height(_int("terrain", terrain, 1), np.ascontiguousarray(a).ravel()).reshape(a.shape)


@dataclass
class Step:
    """One stride's outcome (:meth:`Model.stride`): the next apex ``(t, y, z, vy)`` or the fall.

    ``fall_code`` is "" when the stride reached its apex; ``touchdown`` and ``liftoff`` are dicts
    of the leg events (None where the stride did not get there); ``toe`` the foot's (y, z)."""

    t: float
    y: float
    z: float
    vy: float
    fall_code: str
    fall: Optional[str]
    touchdown: Optional[dict]
    liftoff: Optional[dict]
    toe: Optional[tuple]

    @property
    def fell(self) -> bool:
        return self.fall_code != ""


class Model:
    """A SLIP-family model to step stride by stride, for controllers written in Python::

        m = hoplab.Model("td-slip", k=36, c=0.96)
        s = m.stride((1.3, 1.5), theta=0.35, alpha=0.3)   # (z, vy), or (t, y, z, vy), or a Step
        while not s.fell: s = m.stride(s, theta=my_policy(s))
    """

    def __init__(
        self,
        model: str,
        *,
        k: float = DEFAULT_K,
        c: Optional[float] = None,
        rtol: Optional[float] = None,
        terrain: Optional[int] = None,
    ):
        self.model, self.k, self.c, self.rtol, self.terrain = model, float(k), c, rtol, _terrain(terrain)
        # Validate once, now: a bad model, k, c or rtol is a ValueError here, not at the first stride.
        _hoplab.stride(
            model, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, k=self.k, c=c, rtol=rtol, terrain_id=self.terrain
        )

    def __repr__(self) -> str:
        return f"Model({self.model!r}, k={self.k}, c={self.c}, terrain={self.terrain})"

    def stride(
        self,
        state: Union[Step, Sequence[float]],
        *,
        theta: float,
        alpha: float = 0.0,
        c0: float = 0.0,
        c1: float = 0.0,
    ) -> Step:
        """One application of the apex map from ``state`` with this stride's control."""
        if isinstance(state, Step):
            if state.fell:
                raise ValueError("state: the previous stride fell; there is no apex to start from")
            t, y, z, vy = state.t, state.y, state.z, state.vy
        else:
            s = [float(v) for v in state]
            if len(s) == 2:
                (z, vy), t, y = s, 0.0, 0.0
            elif len(s) == 4:
                t, y, z, vy = s
            else:
                raise ValueError(f"state = {state!r}: give (z, vy), (t, y, z, vy) or a Step")
        r = _hoplab.stride(
            self.model,
            t,
            y,
            z,
            vy,
            float(theta),
            float(alpha),
            float(c0),
            float(c1),
            k=self.k,
            c=None if self.c is None else float(self.c),
            rtol=None if self.rtol is None else float(self.rtol),
            terrain_id=self.terrain,
        )
        nan = float("nan")
        return Step(
            t=r.get("t", nan),
            y=r.get("y", nan),
            z=r.get("z", nan),
            vy=r.get("vy", nan),
            fall_code=r["fall_code"],
            fall=r.get("fall"),
            touchdown=r["touchdown"],
            liftoff=r["liftoff"],
            toe=r["toe"],
        )


def paper_value(model: str, terrain: int, field: str) -> Optional[float]:
    """Paper 2's value of a sweep summary's field for a model on a terrain (Tables 4-6:
    ``fail_pct``, ``returned_pct_robust``, ...; Table 7: ``p_z_mean``, ``p_a_std``, ...), or None
    where the paper has none. The tables exist once, in the library."""
    return _hoplab.paper_value(model, int(terrain), field)


def run(
    file: Union[str, "os.PathLike[str]"],
    out: Union[str, "os.PathLike[str]"],
    shard: Optional[Sequence[int]] = None,
    threads: Optional[int] = None,
    _stop_after_chunks: Optional[int] = None,
) -> Optional[dict]:
    """Runs a scenario file into the folder ``out`` and returns its summary.

    The library's one route of ``hoplab run FILE --out OUT``: the same ``summary.json``, CSV and
    Parquet tables, PNG and SVG figures and animation pages, byte for byte (timing fields such as
    ``seconds`` excepted). Paper 1's summaries record ``file`` as given, as the CLI does. A
    study of more than one unit (every kind but apex, fixed-point, slide, one gait's basin, drops
    sharing a crater) resumes the finished chunks in ``out``;
    ``shard=(i, n)`` computes shard i of n and returns None while other shards' chunks are
    missing (run again without ``shard`` to merge). ``threads``: worker threads (default: all
    cores; the bytes do not depend on it). Every kind runs here; :func:`run_scenario` runs some
    of them in memory instead (DataFrames, no files). Errors in the file are ``ValueError``
    naming the field.
    """
    import os

    name = os.fspath(file)
    with open(name, encoding="utf-8") as f:
        text = f.read()
    pair = None if shard is None else (int(shard[0]), int(shard[1]))
    return _hoplab.run_into(text, name, os.fspath(out), shard=pair, threads=threads,
                            stop_after_chunks=_stop_after_chunks)


def run_scenario(path_or_text: Union[str, "os.PathLike[str]"], as_dataframe: Optional[bool] = None) -> dict:
    """Runs a scenario file (``scenarios/*.toml``, docs/scenarios.md) or its TOML text.

    The file is validated by the library exactly as ``hoplab run`` validates it (errors are
    ``ValueError`` naming the field). Supported kinds and what comes back (a dict):

    - paper 2, ``apex``: ``{"kind", "title", "result": ApexMap}`` (one element);
      ``fixed-point``: ``{"kind", "title", "gaits": Gaits}``; ``stability-map``: ``{"kind",
      "title", "cells": {model: DataFrame}}`` (the ``versus`` model too);
    - paper 1, ``monopod`` and ``simple-monopod``: ``{"kind", "title", "runs": [{"controller",
      "fell", "max_torque", "regions" (monopod: the per-region summary of ``hoplab run --json``),
      "strides": DataFrame, "series": DataFrame (monopod, with [solver] sample_dt)}]}``.

    - paper 1, ``setpoint-map``: ``{"kind", "title", "cells": DataFrame}`` (one row per cell:
      controller, ground, set point, gains, fell, steady errors in %); ``monte-carlo``:
      ``{"kind", "title", "levels": [dict]}`` (per level and controller: success_pct,
      on_target_pct, h_err_pct and xdot_err_pct as {"mean", "std"}); the same records as
      ``hoplab run FILE --json``, computed in parallel.
    - paper 2, ``rough-sweep`` and ``deadbeat``: ``{"kind", "title", "rows": DataFrame,
      "summary": dict}`` (:func:`rough_sweep`, :func:`deadbeat`).

    The drop, hopper, slide and robustness kinds run into a folder, with :func:`run`
    (``hoplab.run(FILE, out=DIR)``, the bytes of ``hoplab run FILE --out DIR``); their tables read
    into pandas from ``DIR`` (docs/data.md). They raise ``NotImplementedError`` here, naming that
    call.
    """
    import os

    text = str(path_or_text)
    if os.path.exists(text):
        with open(text, encoding="utf-8") as f:
            text = f.read()
    kind = _hoplab.scenario_kind(text)
    if kind in (Kind.Monopod, Kind.SimpleMonopod):
        out = _hoplab.run_monopod(text)
        for run in out["runs"]:
            for key in ("strides", "series"):
                if key in run:
                    rows = run[key]
                    run[key] = _frame({k: [r[k] for r in rows] for k in (rows[0] if rows else {})}, as_dataframe)
        return {"kind": kind, **out}
    if kind in (Kind.SetpointMap, Kind.MonteCarlo):
        out = _hoplab.run_monopod_study(text)
        if kind == Kind.SetpointMap:
            rows = out["cells"]
            out["cells"] = _frame({k: [r[k] for r in rows] for k in (rows[0] if rows else {})}, as_dataframe)
        return {"kind": kind, **out}
    if kind not in (Kind.Apex, Kind.FixedPoint, Kind.StabilityMap, Kind.RoughSweep, Kind.Deadbeat):
        raise NotImplementedError(
            f"kind = {kind!r} runs into a folder: hoplab.run(FILE, out=DIR), as hoplab run FILE --out DIR "
            "(tables in DIR, docs/data.md)"
        )
    # The library's reading of the file: every default applied, nothing decided here.
    resolved = _hoplab.paper2_fields(text)
    f = resolved["fields"]
    title = resolved["title"]
    if kind == Kind.Apex:
        terrain = f["terrain"]
        if isinstance(terrain, str) and terrain != "flat":
            raise NotImplementedError(
                f"terrain = {terrain!r}: profile files run with hoplab.run(FILE, out=DIR) or `hoplab run`"
            )
        result = apex_map(f["model"], f["z"], f["vy"], f["theta"], k=f["k"], c=f["c"], rtol=f["rtol"],
                          alpha=f["alpha"], c0=f["c0"], c1=f["c1"], strides=f["strides"], terrain=terrain)
        return {"kind": kind, "title": title, "result": result}
    if kind == Kind.FixedPoint:
        if f["central"]:
            raise NotImplementedError(
                "central = true: central differences run with hoplab.run(FILE, out=DIR) or `hoplab run`"
            )
        gaits = fixed_points(f["model"], f["z"], f["vy"], k=f["k"], c=f["c"], rtol=f["rtol"], theta=f["theta"],
                             step=f["step"])
        return {"kind": kind, "title": title, "gaits": gaits}
    if kind == Kind.StabilityMap:
        common = dict(grid=tuple(resolved["grid_n"]), z_range=(f["z_min"], f["z_max"]),
                      vy_range=(f["vy_min"], f["vy_max"]), rtol=f["rtol"], as_dataframe=as_dataframe)
        cells = {f["model"]: stability_map(f["model"], k=f["k"], c=f["c"], **common)}
        if f["versus"] is not None:
            cells[f["versus"]] = stability_map(f["versus"], k=f["k"], c=resolved["versus_c"], **common)
        return {"kind": kind, "title": title, "cells": cells}
    rows, summary = _study(kind, f, out=None, shard=None, threads=None, executor=None, shards=None,
                           progress=None, as_dataframe=as_dataframe, _stop_after_chunks=None)
    return {"kind": kind, "title": title, "rows": rows, "summary": summary}

