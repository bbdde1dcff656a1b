"""Type stubs of the extension module (hoplab._hoplab); the public API is hoplab/__init__.py."""
from typing import Optional

import numpy as np
import numpy.typing as npt

__version__: str

def apex_map(
    model: str,
    z: npt.NDArray[np.float64],
    vy: npt.NDArray[np.float64],
    theta: npt.NDArray[np.float64],
    alpha: npt.NDArray[np.float64],
    c0: npt.NDArray[np.float64],
    c1: npt.NDArray[np.float64],
    *,
    k: float,
    c: Optional[float],
    strides: int,
    rtol: Optional[float],
    terrain_id: Optional[int],
) -> dict: ...
def stride(
    model: str,
    t: float,
    y: float,
    z: float,
    vy: float,
    theta: float,
    alpha: float,
    c0: float,
    c1: float,
    *,
    k: float,
    c: Optional[float],
    rtol: Optional[float],
    terrain_id: Optional[int],
) -> dict: ...
def fixed_points(
    model: str,
    z: float,
    vy: float,
    *,
    k: float,
    c: Optional[float],
    theta: Optional[float],
    rtol: Optional[float],
    step: Optional[float],
) -> tuple[list[dict], Optional[str]]: ...
def trajectory(
    model: str,
    z: float,
    vy: float,
    theta: float,
    alpha: float,
    c0: float,
    c1: float,
    *,
    k: float,
    c: Optional[float],
    strides: int,
    dt: float,
    rtol: Optional[float],
    terrain_id: Optional[int],
) -> tuple[dict, Optional[str]]: ...
def stability_map(
    model: str,
    *,
    k: float,
    c: Optional[float],
    nz: int,
    nvy: int,
    z_min: float,
    z_max: float,
    vy_min: float,
    vy_max: float,
    rtol: Optional[float],
) -> dict: ...
def defaults() -> dict: ...
def terrain_height(id: int, y: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...
def scenario_kind(text: str) -> str: ...
def kinds() -> list[tuple[str, str]]: ...
def run_monopod(text: str) -> dict: ...
def run_monopod_study(text: str) -> dict: ...
def run_into(
    text: str,
    name: str,
    out: str,
    shard: Optional[tuple[int, int]] = None,
    threads: Optional[int] = None,
    stop_after_chunks: Optional[int] = None,
) -> Optional[dict]: ...
def paper_value(model: str, terrain: int, field: str) -> Optional[float]: ...
FALL_CODES: list[str]
def study_plan(kind: str, config: str, out: Optional[str] = None) -> tuple[int, int, list[int]]: ...
def study_shard(
    kind: str, config: str, index: int, count: int, skip: list[int], threads: Optional[int] = None
) -> dict[int, bytes]: ...
def study_run(
    kind: str,
    config: str,
    *,
    out: Optional[str] = None,
    chunks: Optional[dict[int, bytes]] = None,
    shard: Optional[tuple[int, int]] = None,
    threads: Optional[int] = None,
    progress: Optional[Any] = None,
    stop_after_chunks: Optional[int] = None,
) -> Optional[dict]: ...
def drop(
    *,
    ball: Optional[float],
    upper: Optional[float],
    lower: Optional[float],
    height: float,
    ground: str,
    kg: float,
    ca: float,
    n: float,
    lambda_: float,
    a: Optional[float],
    beta: float,
    bg: float,
    k: float,
    length: float,
    leg_damping: float,
    gravity: float,
    rtol: float,
    dt: float,
) -> tuple[str, str]: ...
def paper2_fields(text: str) -> dict: ...
def kernel(
    q_map: np.ndarray,
    q_fail: np.ndarray,
    s_sizes: list[int],
    q_on_grid: np.ndarray,
    q_m_on_grid: np.ndarray,
) -> dict: ...
def q_value_iteration(
    q_map: np.ndarray,
    s_sizes: list[int],
    rewards: np.ndarray,
    gamma: float,
    q_on_grid: bool,
    q_values: Optional[np.ndarray],
    stopping_threshold: float,
    max_iter: int,
) -> dict: ...
