"""The robustness studies from Python: viability against vibly's own fixtures (its regression
fixture, and a second case computed by running vibly itself, bench/vibly_viability.py), the kernel
and value iteration of a user's map against vibly's satellite fixtures, basins and
the mean first-passage time against their Monte Carlo; errors name the parameter."""

import pathlib

import numpy as np
import pytest

import hoplab

ROOT = pathlib.Path(__file__).resolve().parents[3]
VIBLY = ROOT / "tests" / "data" / "vibly"


def _compare(r, ref, s_grid):
    """Cells that differ, each with the distance of hoplab's next state from the nearest bin edge."""
    same = (r.q_fail == ref["Q_F"]) & (r.q_viable == ref["Q_V"]) & (r.q_map == ref["Q_map"])
    out = []
    for i, j in zip(*np.nonzero(~same)):
        x = r.next_state[i, j, 0]
        d = float(np.min(np.abs(s_grid - x))) if np.isfinite(x) else float("nan")
        out.append(f"state {i}, angle {j}: fail {r.q_fail[i, j]}/{ref['Q_F'][i, j]}, bin {r.q_map[i, j]}/{ref['Q_map'][i, j]}, edge distance {d:.3e}")
    return same, out


def test_viability_equals_vibly_regression_fixture_cell_for_cell():
    ref = np.load(VIBLY / "slip_map.npz")
    K = 8200 / (80 * 9.81)
    E = 0.85 + 5.5**2 / (2 * 9.81)
    S = np.linspace(0.1, 1, 181)[:-1]
    A = np.radians(np.linspace(-10, 70, 161))
    r = hoplab.viability("slip", k=K, energy=E, s_grid=S, theta_grid=A)
    assert r.q_fail.shape == (180, 161) and r.q_viable.shape == (180, 161) and r.s_viable.shape == (180,)
    assert r.q_fail.dtype == bool and r.q_viable.dtype == bool and r.s_viable.dtype == bool
    same, differ = _compare(r, ref, S)
    assert same.all(), "\n".join(differ)
    assert np.array_equal(r.s_viable, ref["Q_V"].any(axis=1))
    assert np.allclose(r.s_measure, ref["S_M"]) and np.allclose(r.q_measure, ref["Q_M"])


def test_viability_equals_vibly_on_a_second_case():
    # vibly run by bench/vibly_viability.py --k 10000 --mass 80 --height 1.0 --speed 4.0
    # --s 0.15,1,121 --a 0,60,91 --save tests/data/vibly/slip_case2.npz
    ref = np.load(VIBLY / "slip_case2.npz")
    r = hoplab.viability("slip", k=10000 / (80 * 9.81), energy=1.0 + 4.0**2 / (2 * 9.81), s_grid=ref["s_grid"], theta_grid=ref["a_grid"])
    same, differ = _compare(r, ref, ref["s_grid"])
    assert same.mean() >= 0.999, "\n".join(differ)
    assert np.array_equal(r.s_viable, ref["Q_V"].any(axis=1))


def test_viability_of_td_slip_over_four_dimensions_and_errors():
    z = np.linspace(0.5, 2.5, 6)
    vy = np.linspace(0.05, 4, 5)
    r = hoplab.viability("td-slip", z_grid=z, vy_grid=vy, theta_grid=np.linspace(0.05, 1, 4), alpha_grid=np.linspace(-1, 2, 3), rtol=1e-10)
    assert r.q_viable.shape == (6, 5, 4, 3) and r.s_viable.shape == (6, 5)
    assert r.next_state.shape == (6, 5, 4, 3, 2)
    # A viable pair never fails, and every state in S_V has a viable action.
    assert not (r.q_viable & r.q_fail).any()
    assert np.array_equal(r.s_viable, r.q_viable.any(axis=(2, 3)))
    assert np.allclose(r.s_measure, r.q_viable.mean(axis=(2, 3)))
    with pytest.raises(ValueError, match="theta"):
        hoplab.viability("slip", energy=2.0, s_grid=[0.2, 0.5], theta_grid=[0.5, 0.4])
    with pytest.raises(ValueError, match="alpha"):
        hoplab.viability("md-slip", z_grid=z, vy_grid=vy, theta_grid=[0.3], alpha_grid=[0.1])


def test_kernel_of_vibly_satellite_fixture_cell_for_cell():
    """vibly's closed_satellite11.npz (301 x 241 states x 11 actions, nearest binning): its
    iteration removes 302,518 non-failing pairs. Q_V and S_M are vibly's compute_QV with
    Q_on_grid all true and project_Q2S(mean), Q_M its map_S2Q without Q_on_grid."""
    d = np.load(VIBLY / "closed_satellite11.npz")
    s_grid = (d["s_grid_0"], d["s_grid_1"])
    k = hoplab.kernel(d["Q_map"], d["Q_F"], s_grid)
    assert int((~d["Q_F"]).sum() - k.q_viable.sum()) == 302518
    assert np.array_equal(k.q_viable, d["Q_V"])
    assert np.array_equal(k.s_viable, d["Q_V"].any(axis=2))
    assert np.array_equal(k.s_m, d["S_M"])
    assert np.array_equal(k.q_m, d["Q_M"])
    # Q_M with the next node itself differs from vibly's edge average; every index read as a bin
    # (vibly's default compute_QV, a misreading of this map) gives another kernel.
    assert not np.array_equal(hoplab.kernel(d["Q_map"], d["Q_F"], s_grid, q_m_on_grid=True).q_m, d["Q_M"])
    assert (hoplab.kernel(d["Q_map"], d["Q_F"], s_grid, q_on_grid=False).q_viable != k.q_viable).sum() > 100000


def test_value_iteration_equals_vibly_satellite_q_value():
    """vibly's satellite_q_value.npz: control.Q_value_iteration on the satellite map (gamma 0.6,
    threshold 1e-6, Q_on_grid all true), warm-started from a zero-penalty run as its test does;
    rewards 1 at s = (10, 0), -1 where s_0 >= 15 or s_0 <= 1."""
    d = np.load(VIBLY / "closed_satellite11.npz")
    ref = np.load(VIBLY / "satellite_q_value.npz")
    s_grid = (d["s_grid_0"], d["s_grid_1"])
    s0, s1 = np.meshgrid(d["s_grid_0"], d["s_grid_1"], indexing="ij")
    shape = d["Q_map"].shape
    home = np.isclose(s0, 10.0) & np.isclose(s1, 0.0)
    lost = (s0 >= float(d["p_radio_range"])) | (s0 <= float(d["p_radius"]))
    r0 = np.broadcast_to(np.where(home, 1.0, 0.0)[..., None], shape).copy()
    r1 = r0 - float(ref["failure_penalty"]) * np.broadcast_to(lost[..., None], shape)
    assert np.array_equal(r1, ref["R_value"])
    warm = hoplab.q_value_iteration(d["Q_map"], s_grid, r0, 0.6, stopping_threshold=1e-6)
    v = hoplab.q_value_iteration(d["Q_map"], s_grid, r1, 0.6, q_values=warm.q_value, stopping_threshold=1e-6)
    assert warm.converged and v.converged and v.sweeps < 1000 and v.max_change < 1e-6
    assert np.abs(v.q_value - ref["Q_value"]).max() <= 1e-8
    # Without the warm start the iteration stops elsewhere, within the threshold's reach.
    cold = hoplab.q_value_iteration(d["Q_map"], s_grid, r1, 0.6, stopping_threshold=1e-6)
    assert np.abs(cold.q_value - ref["Q_value"]).max() < 0.6 / 0.4 * 1e-6 * 2


def test_kernel_errors_name_the_argument():
    q = np.zeros((3, 2), dtype=np.int64)
    f = np.zeros((3, 2), dtype=bool)
    with pytest.raises(ValueError, match="q_fail"):
        hoplab.kernel(q, f[:2], np.arange(3.0))
    with pytest.raises(ValueError, match="pair 1"):
        hoplab.kernel(np.array([[0, 3], [0, 0], [0, 0]]), f, np.arange(3.0))
    with pytest.raises(ValueError, match="below 0"):
        hoplab.kernel(np.array([[0, -1], [0, 0], [0, 0]]), f, np.arange(3.0))
    with pytest.raises(ValueError, match="integer"):
        hoplab.kernel(q.astype(float), f, np.arange(3.0))
    with pytest.raises(ValueError, match="state grid"):
        hoplab.kernel(q, f, np.arange(4.0))
    with pytest.raises(ValueError, match="rewards"):
        hoplab.q_value_iteration(q, np.arange(3.0), np.zeros(6), 0.5)
    with pytest.raises(ValueError, match="gamma"):
        hoplab.q_value_iteration(q, np.arange(3.0), np.zeros((3, 2)), float("nan"))


def test_basins_of_a_stable_gait():
    b = hoplab.basins("td-slip", z=1.8, vy=1.0, states_z=np.linspace(1.7, 1.9, 3), states_vy=np.linspace(0.9, 1.1, 3))
    assert b["converged"].all(), b["arrival"]
    assert b["share"] == 1.0
    cells = hoplab.basins("md-slip", cells=(3, 3), states_z=[1.5], states_vy=[1.0], strides=20, as_dataframe=False)
    assert len(cells["share"]) == 9
    with pytest.raises(ValueError, match="strides"):
        hoplab.basins("td-slip", z=1.8, vy=1.0, strides=0)


def test_mfpt_agrees_with_monte_carlo():
    rows, curves = hoplab.mfpt(sigmas=[0.06], policies=["fixed"], nodes=300, cells=100, episodes=3000)
    (row,) = rows
    assert row["agrees"], row
    assert 5 < row["mfpt"] < 50
    assert curves[0]["mfpt"].shape == (300,) and abs(curves[0]["qsd"].sum() - 1) < 1e-9
    with pytest.raises(ValueError, match="sigmas"):
        hoplab.mfpt(sigmas=[-0.1])
