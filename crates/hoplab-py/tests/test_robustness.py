"""The robustness studies from Python: viability against vibly's own fixtures (its regression
fixture, and a second case computed by running vibly itself, bench/vibly_viability.py), basins and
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
