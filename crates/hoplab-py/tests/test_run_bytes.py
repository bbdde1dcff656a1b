"""``hoplab.run(FILE, out=B)`` and ``hoplab run FILE --out A`` take the library's one route: every
file they write is byte-identical, timing fields excepted; a chunked study stopped part way and
resumed, or run as shards and merged, writes the uninterrupted run's bytes."""

import json
import os
import pathlib
import re
import subprocess

import pytest

import hoplab

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENARIOS = ROOT / "scenarios"

# The files that take over a minute (the full grids: minutes to an hour; paper2-fig7, two
# 100 x 100 TD-SLIP and MD-SLIP maps: about two minutes on 2 cores), run by
# bench/compare_scenarios.py against the previous build instead.
# robustness-mfpt (about two minutes) runs here on a smaller mesh (test_a_small_mfpt_...).
SLOW = {"paper2-tables4-6.toml", "paper2-table7.toml", "robustness-viability-td-slip.toml", "paper2-fig7.toml",
        "robustness-mfpt.toml"}


def _kind(path: pathlib.Path) -> str:
    return hoplab._hoplab.scenario_kind(path.read_text(encoding="utf-8"))


FILES = sorted(p.name for p in SCENARIOS.glob("*.toml") if p.name not in SLOW)
# The studies of more than one unit among them (robustness-basins is one gait, ground-memory's
# drops share one crater: one unit each); the MFPT's file is slow and hopper-10s has one hopper:
# small copies of them are resumed below.
CHUNKED = ["paper2-tables4-6-quick.toml", "paper2-table7-quick.toml", "robustness-viability-slip.toml",
           "paper1-setpoint-map.toml", "paper1-noise.toml", "paper2-fig6.toml", "paper1-fig4.toml",
           "paper1-fig2.toml", "paper1-fig10.toml"]

# Timing fields: wall time in the summaries ("seconds", "run_seconds", ...) and in the markdown
# tables' headings ("the run that wrote this file took 1.2 s").
TIMING = re.compile(rb'"([a-z_]*seconds)": [0-9.e+-]+')
TOOK = re.compile(rb"took [0-9.]+ s")


def _cli():
    for p in (os.environ.get("HOPLAB_BIN"), ROOT / "target" / "release" / "hoplab", ROOT / "target" / "debug" / "hoplab"):
        if p and pathlib.Path(p).exists():
            return str(p)
    return None


def _files(d: pathlib.Path) -> dict:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def _assert_same(name: str, a: pathlib.Path, b: pathlib.Path):
    fa, fb = _files(a), _files(b)
    assert sorted(fa) == sorted(fb), name
    assert "summary.json" in fa
    for k in fa:
        x, y = (TOOK.sub(b"took T", TIMING.sub(rb'"\1": T', f[k])) for f in (fa, fb))
        assert x == y, f"{name}: {k} differs"


needs_cli = pytest.mark.skipif(_cli() is None, reason="the hoplab CLI is not built")


def test_the_kinds_are_the_librarys_table():
    names = vars(hoplab.Kind)
    assert len(names) == 15 and hoplab.Kind.RoughSweep == "rough-sweep" and hoplab.Kind.Mfpt == "mfpt"
    assert {_kind(SCENARIOS / n) for n in FILES} <= set(names.values())


def test_the_files_cover_every_kind():
    kinds = {_kind(SCENARIOS / n) for n in FILES} | {"mfpt"}
    assert kinds == {"drops", "hopper", "slide", "monopod", "simple-monopod", "setpoint-map", "monte-carlo", "apex",
                     "fixed-point", "stability-map", "rough-sweep", "deadbeat", "viability", "basins", "mfpt"}
    assert len(FILES) >= 24


@needs_cli
@pytest.mark.parametrize("name", FILES)
def test_python_run_writes_the_cli_bytes(name, tmp_path):
    file = str(SCENARIOS / name)
    a, b = tmp_path / "cli", tmp_path / "py"
    subprocess.run([_cli(), "run", file, "--out", str(a)], check=True, capture_output=True)
    summary = hoplab.run(file, out=b)
    _assert_same(name, a, b)
    # The summary returned is the one written (non-finite numbers as None).
    written = json.loads((b / "summary.json").read_text(encoding="utf-8"))
    assert summary.keys() == written.keys()


@needs_cli
@pytest.mark.parametrize("name", CHUNKED)
def test_an_interrupted_python_run_resumes_to_the_cli_bytes(name, tmp_path):
    _resumes(name, str(SCENARIOS / name), tmp_path)


def _resumes(name, file, tmp_path):
    a, b, c = tmp_path / "cli", tmp_path / "py", tmp_path / "shards"
    # The CLI stopped after one chunk, as a kill would, then resumed.
    env = dict(os.environ, HOPLAB_STOP_AFTER_CHUNKS="1")
    subprocess.run([_cli(), "run", file, "--out", str(a)], check=True, capture_output=True, env=env)
    assert not (a / "summary.json").exists() and len(list((a / "chunks").glob("*"))) == 1
    subprocess.run([_cli(), "run", file, "--out", str(a)], check=True, capture_output=True)
    # Python stopped after one chunk, then resumed.
    assert hoplab.run(file, out=b, _stop_after_chunks=1) is None
    assert hoplab.run(file, out=b) is not None
    # Two shards, then the merge.
    assert hoplab.run(file, out=c, shard=(0, 2)) is None
    assert hoplab.run(file, out=c, shard=(1, 2)) is not None or hoplab.run(file, out=c) is not None
    hoplab.run(file, out=c)
    for d in (b, c):
        _assert_same(name, a, d)


def _small_mfpt(tmp_path):
    text = (SCENARIOS / "robustness-mfpt.toml").read_text(encoding="utf-8")
    for key, value in (("sigmas", "[0.06]"), ("nodes", "300"), ("cells", "100"), ("refine", "false"),
                       ("episodes", "2000")):
        text = re.sub(rf"(?m)^{key} = .*$", f"{key} = {value}", text)
    file = tmp_path / "mfpt.toml"
    file.write_text(text, encoding="utf-8")
    return file


@needs_cli
def test_an_interrupted_mfpt_resumes_to_the_cli_bytes(tmp_path):
    # Two units (one sigma, two policies), a chunk each.
    _resumes("mfpt", str(_small_mfpt(tmp_path)), tmp_path)


@needs_cli
def test_an_interrupted_pair_of_hoppers_resumes_to_the_cli_bytes(tmp_path):
    text = (SCENARIOS / "hopper-10s.toml").read_text(encoding="utf-8").replace("duration = 10.0", "duration = 1.0")
    table = text[text.index("[[hopper]]"):]
    file = tmp_path / "hoppers.toml"
    file.write_text(text + "\n" + table.replace("thrust = 60.0", "thrust = 40.0").replace('label = "60 N', 'label = "40 N'),
                    encoding="utf-8")
    _resumes("hoppers", str(file), tmp_path)


@needs_cli
def test_interrupted_basins_over_cells_resume_to_the_cli_bytes(tmp_path):
    text = (SCENARIOS / "robustness-basins.toml").read_text(encoding="utf-8")
    text = re.sub(r"(?m)^(z|vy) = .*$", "", text).replace("n = 40 }", "n = 8 }").replace("strides = 200", "strides = 50")
    file = tmp_path / "basins.toml"
    file.write_text(text + "\ncells = [8, 8]\n", encoding="utf-8")
    # 64 cells: two chunks of 50.
    _resumes("basins", str(file), tmp_path)


@needs_cli
def test_a_small_mfpt_writes_the_cli_bytes(tmp_path):
    file = _small_mfpt(tmp_path)
    a, b = tmp_path / "cli", tmp_path / "py"
    subprocess.run([_cli(), "run", str(file), "--out", str(a)], check=True, capture_output=True)
    summary = hoplab.run(file, out=b)
    _assert_same("mfpt", a, b)
    assert [r["sigma"] for r in summary["rows"]] == [0.06, 0.06] and summary["mesh"]["nodes"] == 300


def test_bad_file_is_a_value_error_naming_the_field(tmp_path):
    f = tmp_path / "bad.toml"
    text = (SCENARIOS / "friction-block.toml").read_text(encoding="utf-8")
    f.write_text(re.sub(r"(?m)^duration = .*$", "duration = -1.0", text), encoding="utf-8")
    with pytest.raises(ValueError, match="duration"):
        hoplab.run(f, out=tmp_path / "out")
