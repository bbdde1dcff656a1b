"""The sweep studies from Python run on the library's executor: a call stopped part way resumes
in the same ``out`` to the CLI's bytes; shards on a ``concurrent.futures`` executor or a Dask
cluster merge to the in-process result; rows arrive as NumPy columns."""

import concurrent.futures
import json
import os
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import hoplab

ROOT = pathlib.Path(__file__).resolve().parents[3]
# perturb_on="all": the perturbed runs on terrain 3 too (main's reading before issue 24), which
# keeps the sweep long enough (about 0.5 s) for the progress callback's interrupt, polled every
# 0.1 s, to land part way.
SWEEP = dict(grid=(12, 12), steps=200, perturb_on="all")


def _cli():
    for p in (os.environ.get("HOPLAB_BIN"), ROOT / "target" / "release" / "hoplab", ROOT / "target" / "debug" / "hoplab"):
        if p and pathlib.Path(p).exists():
            return str(p)
    return None


def _same_columns(a: dict, b: dict):
    assert a.keys() == b.keys()
    for k in a:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), k


@pytest.fixture(scope="module")
def in_process():
    return hoplab.rough_sweep(["md-slip"], [3], **SWEEP, as_dataframe=False, progress=False)


def test_rows_are_numpy_columns(in_process):
    rows, summary = in_process
    assert rows["z"].dtype == np.float64 and rows["iz"].dtype == np.uint64 and rows["gait"].dtype == bool
    assert len(rows["model"]) == 144 and set(rows["model"]) == {"md-slip"}
    assert set(f for f in rows["fall_rough"] if f is not None) <= set(hoplab.FALL_CODES) | {"no_gait"}
    assert summary["md-slip"]["3"]["cells"] == 144


@pytest.mark.skipif(_cli() is None, reason="the hoplab CLI is not built")
def test_interrupted_call_resumes_to_the_cli_bytes(tmp_path, in_process):
    d, d2 = tmp_path / "py", tmp_path / "cli"
    # Stopped after two chunks (as a kill would), then by an exception from the progress callback
    # (as Ctrl-C does): each time the finished chunks stay on disk.
    assert hoplab.rough_sweep(["md-slip"], [3], **SWEEP, chunk=20, out=d, _stop_after_chunks=2, progress=False) is None
    assert len(list((d / "chunks").glob("*.csv"))) == 2

    def interrupt(done, total):
        if done > 0:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        hoplab.rough_sweep(["md-slip"], [3], **SWEEP, chunk=20, out=d, progress=interrupt, threads=1)
    assert 2 <= len(list((d / "chunks").glob("*.csv"))) < 8
    rows, summary = hoplab.rough_sweep(["md-slip"], [3], **SWEEP, chunk=20, out=d, as_dataframe=False, progress=False)
    subprocess.run([_cli(), "rough-sweep", "--models", "md-slip", "--terrains", "3", "--grid", "12x12", "--steps", "200",
                    "--perturb-on", "all", "--chunk", "20", "--out", str(d2)], check=True, capture_output=True)
    # Every file the CLI writes (CSV, Parquet, summary, failure maps), through the same writer;
    # tables.md records the wall time of the run that wrote it.
    names = sorted(p.name for p in d2.iterdir() if p.is_file())
    assert names == sorted(p.name for p in d.iterdir() if p.is_file()) and "rough-sweep.parquet" in names
    for name in names:
        if name != "tables.md":
            assert (d / name).read_bytes() == (d2 / name).read_bytes(), name
    assert summary == json.loads((d2 / "summary.json").read_text())
    _same_columns(rows, in_process[0])  # the chunk size does not change the rows
    # The folder holds this sweep: another one there is refused, naming the way out.
    with pytest.raises(RuntimeError, match="different sweep"):
        hoplab.rough_sweep(["md-slip"], [2], **SWEEP, chunk=20, out=d)


def test_shards_on_a_process_pool_merge_to_the_in_process_run(tmp_path, in_process):
    with concurrent.futures.ProcessPoolExecutor(2) as pool:
        rows, summary = hoplab.rough_sweep(["md-slip"], [3], **SWEEP, executor=pool, as_dataframe=False)
    assert summary == in_process[1]
    _same_columns(rows, in_process[0])
    # Three shards into a folder, the last call merging: the same files as one in-process run.
    for i in range(3):
        r = hoplab.rough_sweep(["md-slip"], [3], **SWEEP, out=tmp_path / "s", shard=(i, 3), progress=False)
        assert (r is None) == (i < 2)  # the shard that finds every chunk present merges
    merged = hoplab.rough_sweep(["md-slip"], [3], **SWEEP, out=tmp_path / "s", as_dataframe=False)
    one = hoplab.rough_sweep(["md-slip"], [3], **SWEEP, out=tmp_path / "one", as_dataframe=False)
    assert (tmp_path / "s" / "rough-sweep.csv").read_bytes() == (tmp_path / "one" / "rough-sweep.csv").read_bytes()
    assert merged[1] == one[1] == in_process[1]


def test_shards_on_a_dask_cluster_merge_to_the_in_process_run(in_process):
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            rows, summary = hoplab.rough_sweep(["md-slip"], [3], **SWEEP, executor=client, as_dataframe=False)
    assert summary == in_process[1]
    _same_columns(rows, in_process[0])


def test_deadbeat_runs_on_the_same_executor(tmp_path):
    a = hoplab.deadbeat(["slip"], [3], grid=(3, 3), steps=50, as_dataframe=False, progress=False)
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        b = hoplab.deadbeat(["slip"], [3], grid=(3, 3), steps=50, executor=pool, shards=3, as_dataframe=False)
    assert a[1] == b[1]
    _same_columns(a[0], b[0])
    fixed = hoplab.deadbeat(["slip"], [3], grid=(2, 2), steps=20, desired=(1.5, 3.2), as_dataframe=False)
    assert fixed[1]["slip"]["3"]["no_gait"] == 0


def test_bad_sweep_arguments_name_the_field():
    with pytest.raises(ValueError, match="perturb"):
        hoplab.rough_sweep(["slip"], [1], grid=(2, 2), steps=5, perturb=0.5)
    with pytest.raises(ValueError, match="models"):
        hoplab.rough_sweep(["active-slip"], [1], grid=(2, 2), steps=5)
    with pytest.raises(ValueError, match="terrains"):
        hoplab.rough_sweep(["slip"], [9], grid=(2, 2), steps=5)
    with pytest.raises(ValueError, match="desired"):
        hoplab.deadbeat(["slip"], [3], grid=(2, 2), steps=5, desired="high")
    with pytest.raises(ValueError, match="shard"):
        hoplab.rough_sweep(["slip"], [1], grid=(2, 2), steps=5, shard=(3, 3))


def test_sect5_readings_and_terrain_profiles_from_python():
    """The Sect. 5 readings are keyword arguments; a terrain profile given as a dict (what
    ``hoplab terrain --save`` writes) runs as terrain 8 beside the paper's, here paper terrain
    3's own harmonics, row for row the same as terrain 3."""
    kw = dict(grid=(4, 4), steps=60, as_dataframe=False, progress=False)
    sym = hoplab.rough_sweep(["md-slip"], [3], **kw)[1]
    opt = hoplab.rough_sweep(["md-slip"], [3], md_gait="optimal", **kw)[1]
    assert opt["md-slip"]["3"]["returned_pct"] > sym["md-slip"]["3"]["returned_pct"]
    terms = [[1, 1.0, 0.0], [3, 0.6, 1.1], [7, 0.35, 2.3], [13, 0.2, 0.4]]
    norm = sum(a * a / 2 for _, a, _ in terms)
    scale = 2 * (0.0055175 / norm) ** 0.5  # terrain 3: terrain 2's shape (profiles.rs) doubled
    profile = dict(kind="harmonics", mean=2 * -0.01719, period=10.0, terms=[[n, a * scale, p] for n, a, p in terms])
    rows, summary = hoplab.rough_sweep(["md-slip"], [3], terrain_profiles=[profile], **kw)
    assert set(summary["md-slip"]) == {"3", "8"}
    t = np.asarray(rows["terrain"])
    assert np.allclose(np.asarray(rows["steps_rough"])[t == 3], np.asarray(rows["steps_rough"])[t == 8])
    with pytest.raises(ValueError, match="md_gait|optimal"):
        hoplab.rough_sweep(["md-slip"], [3], md_gait="best", **kw)
    aware = hoplab.deadbeat(["slip"], [6], grid=(2, 2), steps=20, apex_height="ground", as_dataframe=False)[1]
    assert aware["slip"]["6"]["runs"] >= 1
