"""The Python package against the independent references the Rust tests use
(tests/data/reference-values.json, from SciPy), and its contract: broadcasting, errors naming
the parameter, falls as results, the GIL released, DataFrame shapes, CLI equality."""

import json
import os
import pathlib
import shutil
import subprocess
import threading
import time

import numpy as np
import pytest

import hoplab

ROOT = pathlib.Path(__file__).resolve().parents[3]
REFERENCE = json.loads((ROOT / "tests" / "data" / "reference-values.json").read_text())


def _model(c):
    return "slip" if c == 0.0 else "dissipative-slip"


def test_apex_map_reproduces_the_reference_apexes_and_falls():
    rows = REFERENCE["slip_apex_map"]["rows"]
    for c in sorted({r["c"] for r in rows}):
        sel = [r for r in rows if r["c"] == c]
        z, vy, th = (np.array([r[key] for r in sel]) for key in ("za0", "yd0", "theta_td"))
        out = hoplab.apex_map(_model(c), z, vy, th, k=36.0, c=c)
        for i, r in enumerate(sel):
            if r["status"] == "ok":
                assert out.fall_code[i] == ""
                assert abs(out.z[i] - r["za1"]) < 1e-8 and abs(out.vy[i] - r["yd1"]) < 1e-8, r
                assert abs(out.liftoff["t"][i] - out.touchdown["t"][i] - r["t_stance"]) < 1e-8
                assert abs(out.touchdown["rdot"][i] - r["rd_td"]) < 1e-10
            else:
                assert out.fall_code[i] == r["status"], (r, out.fall_code[i])
                assert np.isnan(out.z[i]) and np.isnan(out.vy[i])
                assert out.strides_completed[i] == 0


def test_fixed_points_find_the_reference_angles_with_the_right_verdict():
    for r in REFERENCE["slip_fixed_points"]["rows"]:
        gaits = hoplab.fixed_points("slip", z=r["za"], vy=r["yd"], k=36.0, c=0.0)
        g = min(gaits, key=lambda g: abs(g.theta - r["theta_td"]))
        assert abs(g.theta - r["theta_td"]) < 1e-7
        assert g.stable == r["stable"]
        nontrivial = g.eigenvalues[1 - g.trivial_eigenvalue]
        assert abs(nontrivial - r["nontrivial_eigenvalue"]) < 1e-7  # exact Jacobian
        assert g.jacobian.shape == (2, 2) and "variational" in g.jacobian_method
    r = REFERENCE["md_slip_symmetric_fixed_points"]["rows"][0]
    (g,) = hoplab.fixed_points("md-slip", z=r["za"], vy=r["yd"], k=36.0, c=0.96)
    assert abs(g.theta - r["theta_td"]) < 1e-9 and g.stable == r["stable"]
    (fd,) = hoplab.fixed_points("md-slip", z=r["za"], vy=r["yd"], step=1e-5)
    assert "difference" in fd.jacobian_method
    nontrivial = lambda x: x.eigenvalues[1 - x.trivial_eigenvalue]
    assert abs(nontrivial(fd) - nontrivial(g)) < 1e-5
    none = hoplab.fixed_points("dissipative-slip", z=1.2, vy=1.0)
    assert len(none) == 0 and "loses energy" in none.reason


def test_arguments_broadcast_like_numpy():
    z = np.linspace(1.05, 1.3, 4)[:, None]
    vy = np.array([1.5, 2.0, 2.5])
    out = hoplab.apex_map("slip", z, vy, 0.4, strides=3)
    assert out.z.shape == out.vy.shape == out.fall_code.shape == (4, 3)
    assert out.touchdown["t"].shape == (4, 3)
    assert not out.fell.any()
    one = hoplab.apex_map("slip", float(z[2, 0]), 2.0, 0.4, strides=3)
    assert one.z.shape == ()
    assert one.z == out.z[2, 1] and one.vy == out.vy[2, 1]  # bit for bit
    mixed = hoplab.apex_map("slip", z, np.array([0.5, 1.0, 1.5]), 0.3)
    assert set(mixed.fall_code.ravel()) >= {"", "backward"}
    with pytest.raises(ValueError, match="broadcast"):
        hoplab.apex_map("slip", [1.1, 1.2], [0.5, 0.6, 0.7], 0.1)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: hoplab.apex_map("slip", 1.2, 1.0, 0.3, k=-1.0), "k"),
        (lambda: hoplab.apex_map("slip", 1.2, 1.0, 0.3, c=0.5), "c"),
        (lambda: hoplab.apex_map("slip", 1.2, 1.0, 2.0), "theta"),
        (lambda: hoplab.apex_map("slip", [1.2, float("nan")], 1.0, 0.3), "z"),
        (lambda: hoplab.apex_map("slip", 1.2, 1.0, 0.3, alpha=0.2), "alpha"),
        (lambda: hoplab.apex_map("slip", 1.2, 1.0, 0.3, rtol=0.5), "rtol"),
        (lambda: hoplab.apex_map("slip", 1.2, 1.0, 0.3, strides=0), "strides"),
        (lambda: hoplab.apex_map("unicycle", 1.2, 1.0, 0.3), "model"),
        (lambda: hoplab.apex_map("slip", 1.2, 1.0, 0.3, terrain=9), "terrain"),
        (lambda: hoplab.fixed_points("slip", 0.5, 1.0), "z"),
        (lambda: hoplab.fixed_points("slip", 1.2, 1.0, theta=0.2), "theta"),
        (lambda: hoplab.trajectory("slip", 1.2, 1.0, 0.2, dt=0.0), "dt"),
        (lambda: hoplab.stability_map("slip", grid=(0, 3)), "grid"),
        (lambda: hoplab.Model("td-slip", k=0.0), "k"),
    ],
)
def test_invalid_arguments_raise_value_error_naming_the_parameter(call, name):
    with pytest.raises(ValueError) as e:
        call()
    assert name in str(e.value), str(e.value)


def test_a_fall_is_a_result_not_an_exception():
    out = hoplab.apex_map("slip", [1.1, 0.9], 0.5, 0.1)  # 0.9 < cos(0.1): the foot never lands
    assert list(out.fall_code) == ["", "no_touchdown"]
    assert list(out.fell) == [False, True]
    s = hoplab.Model("slip").stride((0.9, 0.5), theta=0.1)
    assert s.fell and s.fall_code == "no_touchdown" and s.touchdown is None


def test_a_controller_written_in_python_steps_the_model():
    """A deadbeat-style loop: each stride picks the flat-ground gait's theta; the run stays on it."""
    (g,) = [g for g in hoplab.fixed_points("md-slip", z=1.02, vy=2.3) if g.stable]
    m = hoplab.Model("md-slip", c=0.96)
    s = m.stride((1.02, 2.3), theta=g.theta)
    for _ in range(20):
        s = m.stride(s, theta=g.theta)
    assert not s.fell and abs(s.z - 1.02) < 1e-6 and abs(s.vy - 2.3) < 1e-6
    assert s.t > 0 and s.y > 0  # time and position carry on from stride to stride
    with pytest.raises(ValueError, match="state"):
        m.stride((1.0,), theta=0.1)


def test_trajectory_and_stability_map_are_dataframes_with_the_documented_columns():
    pd = pytest.importorskip("pandas")
    tr = hoplab.trajectory("slip", 1.02, 2.3, 0.4349372362269446, strides=3, dt=0.01)
    assert isinstance(tr, pd.DataFrame)
    assert list(tr.columns) == ["stride", "phase", "t", "y", "z", "ydot", "zdot", "r", "theta", "torque", "dr_act"]
    assert set(tr["phase"]) == {"flight", "stance"} and tr["stride"].max() == 2 and tr.attrs["fall_code"] == ""
    assert np.all(np.diff(tr["t"].to_numpy()) >= 0)
    stance = tr[tr.phase == "stance"]
    # The conservative stance conserves energy (paper 2, eq. 2, k = 36) to the tolerance.
    r, th = stance["r"].to_numpy(), stance["theta"].to_numpy()
    e = 0.5 * (stance["ydot"] ** 2 + stance["zdot"] ** 2) + 18.0 * (1 - r) ** 2 + stance["z"]
    assert np.ptp(e.to_numpy()) < 1e-9
    m = hoplab.stability_map("slip", grid=(4, 5))
    assert isinstance(m, pd.DataFrame) and len(m) == 20 and m["stable"].dtype == bool
    d = hoplab.stability_map("slip", grid=(4, 5), as_dataframe=False)
    assert isinstance(d, dict) and d["z"].shape == (20,)
    np.testing.assert_array_equal(m["theta_td"].to_numpy(), d["theta_td"])


def test_the_work_runs_with_the_gil_released():
    """A 200,000-element map in a thread: the main thread keeps running Python meanwhile."""
    n = 200_000
    z, vy, th = np.full(n, 1.02), np.full(n, 2.3), np.full(n, 0.4349372362269446)
    done = threading.Event()
    result = {}

    def work():
        result["out"] = hoplab.apex_map("slip", z, vy, th, c=0.0, rtol=1e-10)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    ticks = 0
    while not done.is_set():
        ticks += 1  # pure Python: runs only while the map does not hold the GIL
        time.sleep(0.001)
    t.join()
    assert ticks > 20, f"the main thread ran only {ticks} times during the map"
    out = result["out"]
    assert out.z.shape == (n,) and not out.fell.any()


def _cli():
    """The CLI built in this checkout (cargo build --release, or cargo test's debug build)."""
    for profile in ("release", "debug"):
        exe = ROOT / "target" / profile / "hoplab"
        if exe.exists():
            return str(exe)
    return shutil.which("hoplab")


@pytest.mark.skipif(_cli() is None, reason="the hoplab CLI is not built (cargo build --release)")
def test_results_equal_the_cli_to_the_last_bit():
    args = ["apex", "--model", "td-slip", "--z", "1.3", "--vy", "1.5", "--theta", "0.35", "--alpha", "0.3"]
    cli = json.loads(subprocess.run([_cli(), *args, "--strides", "5", "--json"], capture_output=True, check=True).stdout)
    out = hoplab.apex_map("td-slip", 1.3, 1.5, 0.35, alpha=0.3, strides=5)
    assert float(out.z) == cli["z"] and float(out.vy) == cli["vy"], (out, cli)
    cli = json.loads(
        subprocess.run([_cli(), "fixed-point", "--model", "slip", "--z", "1.02", "--vy", "2.3", "--json"],
                       capture_output=True, check=True).stdout
    )
    gaits = hoplab.fixed_points("slip", 1.02, 2.3)
    assert [g.theta for g in gaits] == [g["theta"] for g in cli["fixed_points"]]


SCENARIOS = ROOT / "scenarios"


def test_run_scenario_runs_paper2_files_like_the_api():
    out = hoplab.run_scenario(SCENARIOS / "paper2-fig2.toml")
    direct = hoplab.apex_map("slip", 1.02, 2.3, 0.4349372362269446)
    assert out["kind"] == "apex" and float(out["result"].z) == float(direct.z)
    gaits = hoplab.run_scenario(SCENARIOS / "paper2-mdslip-symmetric.toml")["gaits"]
    r = REFERENCE["md_slip_symmetric_fixed_points"]["rows"][0]
    assert abs(gaits[0].theta - r["theta_td"]) < 1e-9
    text = (SCENARIOS / "paper2-fig6.toml").read_text().replace('"100x100"', '"6x5"')
    cells = hoplab.run_scenario(text, as_dataframe=False)["cells"]
    assert set(cells) == {"slip", "md-slip"} and cells["slip"]["z"].shape == (30,)
    with pytest.raises(NotImplementedError, match="hoplab run"):
        hoplab.run_scenario(SCENARIOS / "paper1-fig4.toml")
    with pytest.raises(ValueError, match="theta_td"):
        hoplab.run_scenario((SCENARIOS / "paper2-fig2.toml").read_text().replace("theta =", "theta_td ="))


def test_run_scenario_runs_paper1_monopods_into_dataframes():
    pd = pytest.importorskip("pandas")
    out = hoplab.run_scenario(SCENARIOS / "paper1-fig2.toml")
    assert out["kind"] == "simple-monopod" and [r["controller"] for r in out["runs"]] == ["raibert", "mp"]
    mp = out["runs"][1]
    assert isinstance(mp["strides"], pd.DataFrame) and len(mp["strides"]) == 30 and mp["fell"] is None
    # Fig. 2 as the Rust test states it: MP holds 0.35 m within 1% and 1 m/s within 2%.
    last = mp["strides"].iloc[-1]
    assert abs(last["apex_height"] - 0.35) < 0.01 * 0.35 and abs(last["forward_speed"] - 1.0) < 0.02


def test_run_scenario_runs_paper1_maps_and_noise():
    text = (SCENARIOS / "paper1-raibert-gains.toml").read_text()
    out = hoplab.run_scenario(text, as_dataframe=False)
    assert out["kind"] == "setpoint-map" and len(out["cells"]["fell"]) == 77
    # Fig. 10's Raibert gains (k_x 0.125 s, -1 N m) fall on the moderate ground, region 1.
    i = [j for j, (x, y) in enumerate(zip(out["cells"]["x"], out["cells"]["y"])) if abs(x - 0.125) < 1e-9 and y == -1.0][0]
    assert out["cells"]["fell_region"][i] == 1
    noisy = (SCENARIOS / "paper1-noise.toml").read_text().replace("runs = 40", "runs = 2")
    a, b = hoplab.run_scenario(noisy), hoplab.run_scenario(noisy)
    assert a == b and a["kind"] == "monte-carlo" and len(a["levels"]) == 8
    assert a["levels"][0]["controller"] == "x-mp-ii" and a["levels"][0]["success_pct"] == 100.0


@pytest.mark.skipif(_cli() is None, reason="the hoplab CLI is not built")
def test_sweeps_equal_the_cli_rows_and_summaries(tmp_path):
    for name, fn, extra in [("rough-sweep", hoplab.rough_sweep, ["--terrains", "1,3"]), ("deadbeat", hoplab.deadbeat, ["--terrains", "3"])]:
        out = tmp_path / name
        cli = subprocess.run([_cli(), name, "--grid", "4x3", "--steps", "30", *extra, "--out", str(out), "--json"],
                             capture_output=True, check=True)
        terrains = [int(t) for t in extra[1].split(",")]
        rows, summary = fn(terrains=terrains, grid=(4, 3), steps=30, as_dataframe=False)
        assert summary == json.loads(cli.stdout), name
        assert len(rows["model"]) == 3 * 12 * len(terrains)
    pd = pytest.importorskip("pandas")
    rows, _ = hoplab.rough_sweep("md-slip", 1, grid=(2, 2), steps=10)
    assert isinstance(rows, pd.DataFrame) and len(rows) == 4 and set(rows["stable"].dropna()) <= {True, False}


def test_drop_matches_the_reference_ball_drops_and_the_two_body_counts():
    """Paper 1, Fig. 4 against the shared notes' SciPy values; Figs. 5-6's five recompressions."""
    for r in REFERENCE["viscoplastic_ball_drop"]["rows"]:
        out, samples = hoplab.drop(1.0, height=0.5, kg=r["kg"], ca=0.2, n=1.5, lambda_=r["lambda"], as_dataframe=False)
        assert abs(out["max_depth"] - r["y_cmax_m"]) < 1e-8 * max(1.0, r["y_cmax_m"]) + 1e-12
        assert abs(out["residual_depth"] - r["y_e_m"]) < 1e-9
        assert abs(out["rebound_velocity"] - r["rebound_velocity_mps"]) < 1e-7
        assert out["energy_balance_error"] < 1e-6 and samples == {}
    two, series = hoplab.drop(upper=4.0, lower=0.1, height=0.01, kg=1e6, a=0.5, beta=1.0, rtol=1e-10, dt=1e-5)
    assert two["recompressions"] == 5 and two["rebounds"] == 0
    assert len(series) > 100 and list(series.columns)[:4] == ["t", "depth", "velocity", "force"]
    with pytest.raises(ValueError, match="ball"):
        hoplab.drop()
    with pytest.raises(ValueError, match="kg"):
        hoplab.drop(1.0, kg=0.0)
    with pytest.raises(ValueError, match="ground"):
        hoplab.drop(1.0, ground="sand")


def test_fig10_from_python_holds_the_papers_set_points():
    """Paper 1, Fig. 10 through run_scenario: x-MP-II within 1 % in height and 2 % in speed on
    every ground (the Rust test's bounds), the same region summary as `hoplab run --json`."""
    out = hoplab.run_scenario(SCENARIOS / "paper1-fig10.toml", as_dataframe=False)
    (xmp,) = [r for r in out["runs"] if r["controller"] == "x-mp-ii"]
    assert xmp["fell"] is None and len(xmp["regions"]) == 3
    for g in xmp["regions"]:
        assert abs(g["h_mean"] - g["h_des"]) < 0.01 * g["h_des"], g
        assert abs(g["xdot_mean"] - g["xdot_des"]) < 0.02 * g["xdot_des"], g
    if _cli() is not None:
        cli = json.loads(subprocess.run([_cli(), "run", str(SCENARIOS / "paper1-fig10.toml"), "--out",
                                         str(ROOT / "target" / "py-fig10"), "--json"], capture_output=True, check=True).stdout)
        assert [r for r in cli["regions"] if r["controller"] == "x-mp-ii"] == xmp["regions"]


def test_run_scenario_reads_the_file_as_the_library_does():
    """Defaults and derived fields come from the library: terrains "3, 2" run as 2, 3 (sorted, as
    the CLI), the grid and the sweep's damping as the command's defaults."""
    text = (SCENARIOS / "paper2-table7-quick.toml").read_text().replace('grid = "10x10"', 'grid = "3x2"\nterrains = "3, 2"')
    out = hoplab.run_scenario(text, as_dataframe=False)
    rows, summary = hoplab.deadbeat(terrains=[2, 3], grid=(3, 2), steps=100, as_dataframe=False)
    assert out["summary"] == summary and out["rows"].keys() == rows.keys()
    for k, v in rows.items():
        assert np.array_equal(np.asarray(out["rows"][k]), np.asarray(v), equal_nan=np.asarray(v).dtype.kind == "f"), k
    with pytest.raises(ValueError, match="terrains"):
        hoplab.run_scenario(text.replace('"3, 2"', '"0-9"'))


def test_apex_map_on_arrays_runs_in_lanes_with_the_bits_of_one_call_per_element():
    """hoplab.apex_map on arrays batches its stances in SIMD lanes (docs/lanes.md); each element
    is bit for bit the map applied to it alone (a batch of one), for the numerically integrated
    stances (SLIP, TD-SLIP) on flat and rough ground."""
    z = np.linspace(1.0, 1.4, 37)
    vy = np.linspace(1.6, 2.9, 37)
    for model, alpha, terrain in [("slip", 0.0, None), ("td-slip", 0.3, None), ("td-slip", 0.3, 3)]:
        many = hoplab.apex_map(model, z, vy, 0.43, alpha=alpha, strides=4, rtol=1e-10, terrain=terrain)
        for i in range(len(z)):
            one = hoplab.apex_map(model, float(z[i]), float(vy[i]), 0.43, alpha=alpha, strides=4, rtol=1e-10,
                                  terrain=terrain)
            assert many.strides_completed[i] == one.strides_completed
            for key in ("z", "vy"):
                a, b = np.float64(getattr(many, key)[i]), np.float64(getattr(one, key))
                assert (np.isnan(a) and np.isnan(b)) or a.tobytes() == b.tobytes(), (model, i, key, a, b)
        assert many.strides_completed.max() == 4


def test_paper_values_come_from_the_library_tables():
    # Paper 2, Table 4 (SLIP, terrain 1), Table 6 (MD-SLIP, terrain 2), Table 7 (MD-SLIP, terrain 7).
    assert hoplab.paper_value("slip", 1, "fail_pct") == 77.67
    assert hoplab.paper_value("md-slip", 2, "returned_pct_robust") == 78.74
    assert hoplab.paper_value("md-slip", 7, "p_a_mean") == 0.246
    assert hoplab.paper_value("slip", 8, "fail_pct") is None
    assert hoplab.paper_value("slip", 1, "cells") is None
    with pytest.raises(ValueError):
        hoplab.paper_value("slipp", 1, "fail_pct")
