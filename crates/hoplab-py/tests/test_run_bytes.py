"""``hoplab.run(FILE, out=B)`` and ``hoplab run FILE --out A`` take the library's one route: every
file they write is byte-identical, the summary's wall time (``seconds``) excepted."""

import json
import os
import pathlib
import re
import subprocess

import pytest

import hoplab

ROOT = pathlib.Path(__file__).resolve().parents[3]

# Every paper-1 scenario file: each finishes in seconds (paper1-noise, the longest, in 8 s on
# the release build).
PAPER1 = sorted(
    p.name
    for p in (ROOT / "scenarios").glob("*.toml")
    if hoplab._hoplab.scenario_kind(p.read_text(encoding="utf-8"))
    in {"drops", "hopper", "slide", "monopod", "simple-monopod", "setpoint-map", "monte-carlo"}
)

# The one timing field a summary holds: wall time.
TIMING = re.compile(rb'\n  "seconds": [^\n]*\n')


def _cli():
    for p in (os.environ.get("HOPLAB_BIN"), ROOT / "target" / "release" / "hoplab", ROOT / "target" / "debug" / "hoplab"):
        if p and pathlib.Path(p).exists():
            return str(p)
    return None


def _files(d: pathlib.Path) -> dict:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def _same_bytes(name: str, tmp_path: pathlib.Path):
    file = str(ROOT / "scenarios" / name)
    a, b = tmp_path / "cli", tmp_path / "py"
    subprocess.run([_cli(), "run", file, "--out", str(a), "--json"], check=True, capture_output=True)
    summary = hoplab.run(file, out=b)
    fa, fb = _files(a), _files(b)
    assert sorted(fa) == sorted(fb)
    assert len(fa) >= 2
    for k in fa:
        x, y = fa[k], fb[k]
        if k == "summary.json":
            x, y = TIMING.sub(b"\n", x), TIMING.sub(b"\n", y)
        assert x == y, f"{name}: {k} differs"
    # The summary returned is the one written (non-finite numbers as None).
    written = json.loads(fb["summary.json"])
    assert summary["kind"] == written["kind"] and summary["title"] == written["title"]
    assert summary.get("scenario") == file


def test_every_paper1_kind_has_a_file():
    kinds = {hoplab._hoplab.scenario_kind((ROOT / "scenarios" / n).read_text(encoding="utf-8")) for n in PAPER1}
    assert len(PAPER1) >= 13 and len(kinds) == 7


@pytest.mark.skipif(_cli() is None, reason="the hoplab CLI is not built")
@pytest.mark.parametrize("name", PAPER1)
def test_python_run_writes_the_cli_bytes(name, tmp_path):
    _same_bytes(name, tmp_path)


def test_paper2_kinds_point_to_their_routes(tmp_path):
    with pytest.raises(NotImplementedError, match="run_scenario"):
        hoplab.run(ROOT / "scenarios" / "paper2-fig2.toml", out=tmp_path / "x")


def test_bad_file_is_a_value_error_naming_the_field(tmp_path):
    f = tmp_path / "bad.toml"
    text = (ROOT / "scenarios" / "friction-block.toml").read_text(encoding="utf-8")
    f.write_text(re.sub(r"(?m)^duration = .*$", "duration = -1.0", text), encoding="utf-8")
    with pytest.raises(ValueError, match="duration"):
        hoplab.run(f, out=tmp_path / "out")
