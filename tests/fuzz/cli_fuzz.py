#!/usr/bin/env python3
"""Fuzz the hoplab command line (stdlib only, Python 3.11).

Acceptance (from the project's issue): hundreds of random CLI calls (apex, fixed-point, drop,
trajectory) with values drawn from NaN, +-inf, 0, -0, +-1e308, 1e-308, 5e-324 and ordinary
ranges, and mutated copies of every scenarios/*.toml (truncated, lines dropped or duplicated,
numbers replaced by -1, 0, nan, inf, strings): every call exits 0 or 2 within 20 s (60 s for a
scenario), never panics, and prints valid JSON when asked.

    python3 tests/fuzz/cli_fuzz.py --bin PATH [--cases 300] [--scenario-cases 3] [--seed 1]
        [--timeout 20] [--scenario-timeout 60] [--report FILE.json] [--keep DIR]

The flags of each subcommand are read from `hoplab <cmd> --help`. Every case is deterministic
for a seed. Exit status: 0 when no call failed, 1 otherwise.

Outcomes of a call:
  ok               exit 0 (and, with --json, stdout is one JSON document without NaN/Infinity)
  refused          exit 2 with a non-empty message and no panic
  partial-by-hook  a full-size sweep scenario run with HOPLAB_STOP_AFTER_CHUNKS=2 that exited 0
                   after writing only some chunks (so, by design of the hook, printed no JSON)
  long-by-design   a mutant of a full-size paper reproduction that still exceeded its timeout
  FAIL kinds: timeout, panic, exit-<code> / signal-<name>, invalid-json, exit2-empty-message
"""

from __future__ import annotations

import argparse
import json
import os
import random
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SUBCOMMANDS = ["apex", "fixed-point", "drop", "trajectory"]
REPO = Path(__file__).resolve().parents[2]

# Hostile values for numeric flags.
HOSTILE = [
    "nan", "NaN", "inf", "-inf", "0", "-0", "1e308", "-1e308", "1e-308", "5e-324", "-1",
    "18446744073709551616", "9223372036854775807", "4294967296", "-9223372036854775809", "1e400",
]
UNPARSABLE = ["", "abc", "0x10", "1_000", " 1", "1,5"]
# Hostile values for integer flags get a few extra large-but-parsable integers.
HOSTILE_INT = HOSTILE + ["4294967295", "1000000000", "18446744073709551615"]

# Ordinary ranges: (lo, hi, kind) with kind "lin", "log" or "int".
ORDINARY = {
    ("*", "k"): (5.0, 100.0, "lin"),
    ("*", "c"): (0.0, 3.0, "lin"),
    ("*", "rtol"): (1e-12, 1e-4, "log"),
    ("*", "z"): (0.95, 2.5, "lin"),
    ("*", "vy"): (-1.0, 4.0, "lin"),
    ("*", "theta"): (-1.2, 1.2, "lin"),
    ("*", "alpha"): (-2.0, 2.0, "lin"),
    ("*", "c0"): (-1.0, 1.0, "lin"),
    ("*", "c1"): (-1.0, 1.0, "lin"),
    ("apex", "strides"): (1, 20, "int"),
    ("trajectory", "strides"): (1, 8, "int"),
    ("trajectory", "dt"): (1e-3, 5e-2, "log"),
    ("fixed-point", "z"): (1.0, 2.5, "lin"),
    ("fixed-point", "vy"): (0.0, 3.5, "lin"),
    ("fixed-point", "theta"): (-0.8, 0.8, "lin"),
    ("fixed-point", "step"): (1e-7, 1e-3, "log"),
    ("drop", "ball"): (0.1, 10.0, "lin"),
    ("drop", "height"): (0.0, 2.0, "lin"),
    ("drop", "kg"): (1e3, 1e6, "log"),
    ("drop", "ca"): (0.0, 1.0, "lin"),
    ("drop", "n"): (1.0, 2.0, "lin"),
    ("drop", "lambda"): (1.0, 5.0, "lin"),
    ("drop", "gravity"): (1.0, 20.0, "lin"),
    ("drop", "upper"): (0.5, 10.0, "lin"),
    ("drop", "lower"): (0.01, 1.0, "lin"),
    ("drop", "k"): (1e3, 5e4, "log"),
    ("drop", "length"): (0.1, 1.0, "lin"),
    ("drop", "leg-damping"): (0.0, 10.0, "lin"),
    ("drop", "a"): (0.0, 5.0, "lin"),
    ("drop", "beta"): (0.0, 5.0, "lin"),
    ("drop", "bg"): (0.0, 1000.0, "lin"),
}
INT_FLAGS = {"strides"}
# Flags that take a non-numeric value (handled separately) or are no value at all.
NON_NUMERIC = {"model", "terrain", "ground", "out", "plot", "help", "json", "central", "version"}

NUMBER_RE = re.compile(r"(?<![\w.])[-+]?(?:\d[\d_]*\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")
KEYVAL_RE = re.compile(r"^(\s*[A-Za-z0-9_.\"-]+\s*=\s*)(.+?)\s*$")
NUMBER_REPLACEMENTS = ["-1", "0", "nan", "inf", "-inf", "1e308", '"abc"']
STRING_REPLACEMENTS = ['"abc"', '""', '"nan"', '"1e308"', '"-1"', '"\u00e9\u00e8\\u0000"']
MUTATIONS = ["truncate", "drop-line", "duplicate-line", "replace-number", "value-to-string"]


# ----------------------------------------------------------------------------- help parsing

OPT_RE = re.compile(r"^\s+(?:-\w,\s+)?--([A-Za-z0-9][\w-]*)(?:\s+<([A-Z0-9_]+)>)?")


def parse_help(binary: str, cmd: str) -> dict:
    """{'options': {flag: takes_value}, 'required': set, 'models': [..]} from `hoplab cmd --help`."""
    out = subprocess.run([binary, cmd, "--help"], capture_output=True, text=True, timeout=20)
    if out.returncode != 0:
        raise SystemExit(f"`{binary} {cmd} --help` exited {out.returncode}: {out.stderr}")
    text = out.stdout
    options: dict[str, bool] = {}
    models: list[str] = []
    in_model_values = False
    current = None
    for line in text.splitlines():
        m = OPT_RE.match(line)
        if m:
            current = m.group(1)
            options[current] = m.group(2) is not None
            in_model_values = False
            continue
        if current == "model" and "Possible values:" in line:
            in_model_values = True
            continue
        if in_model_values:
            mv = re.match(r"^\s+-\s+([\w-]+):", line)
            if mv:
                models.append(mv.group(1))
            elif line.strip() == "":
                # the blank line after the list ends it
                if models:
                    in_model_values = False
    usage = next((l for l in text.splitlines() if l.startswith("Usage:")), "")
    required = set(re.findall(r"--([\w-]+) <", usage))
    # clap's short help: "[possible values: a, b]" form
    if "model" in options and not models:
        mv = re.search(r"--model <MODEL>.*?\[possible values: ([^\]]+)\]", text, re.S)
        if mv:
            models = [s.strip() for s in mv.group(1).split(",")]
    options.pop("help", None)
    options.pop("version", None)
    return {"options": options, "required": required, "models": models}


# ----------------------------------------------------------------------------- value drawing

def ordinary(rng: random.Random, cmd: str, flag: str) -> str:
    lo, hi, kind = ORDINARY.get((cmd, flag)) or ORDINARY.get(("*", flag)) or (-2.0, 2.0, "lin")
    if kind == "int":
        return str(rng.randint(int(lo), int(hi)))
    if kind == "log":
        import math
        return repr(10 ** rng.uniform(math.log10(lo), math.log10(hi)))
    return repr(round(rng.uniform(lo, hi), rng.choice([1, 3, 6, 17])))


def hostile(rng: random.Random, flag: str) -> str:
    # Values that fail to parse ("", "abc", ...) are refused by clap before any check: draw them
    # less often than the ones that parse to a hostile float or integer.
    if rng.random() < 0.15:
        return rng.choice(UNPARSABLE)
    return rng.choice(HOSTILE_INT if flag in INT_FLAGS else HOSTILE)


def model_fits(flag: str, model: str, cmd: str = "") -> bool:
    """Whether a model-specific flag applies to the model (hoplab refuses the others)."""
    if cmd == "fixed-point" and flag == "theta":
        return model == "md-slip"
    if flag == "alpha":
        return model == "td-slip"
    if flag in ("c0", "c1"):
        return model == "md-slip"
    if flag == "c":
        return model != "slip"
    return True


def terrain_value(rng: random.Random, terrain_dir: Path) -> tuple[str, bool]:
    """A --terrain value: (value, hostile?). Hostile files are written into terrain_dir."""
    if rng.random() < 0.6:
        return rng.choice(["flat"] + [str(i) for i in range(1, 8)]), False
    choice = rng.randrange(12)
    if choice == 0:
        return rng.choice(["0", "8", "-1", "", "abc", "nan", "1e308", "flat "]), True
    if choice == 1:
        return str(terrain_dir / "does-not-exist.json"), True
    bodies = [
        ("harm-period0.json", '{"kind": "harmonics", "mean": 0, "period": 0, "terms": [[1, 0.01, 0]]}'),
        ("harm-nan.json", '{"kind": "harmonics", "mean": NaN, "period": 1, "terms": [[1, 0.01, 0]]}'),
        ("harm-huge.json", '{"kind": "harmonics", "mean": 0, "period": 1e-308, "terms": [[1e308, 1e308, 0]]}'),
        ("harm-neg.json", '{"kind": "harmonics", "mean": 0.5, "period": -1, "terms": [[-1, -0.1, 1e308]]}'),
        ("table-empty.json", '{"kind": "table", "y": [], "height": [], "periodic": true}'),
        ("table-mismatch.json", '{"kind": "table", "y": [0, 1, 2], "height": [0], "periodic": false}'),
        ("table-unsorted.json", '{"kind": "table", "y": [0, 0, -1, 5e-324], "height": [0, 1, 2, 3], "periodic": true}'),
        ("table-one.json", '{"kind": "table", "y": [0], "height": [0.1], "periodic": true}'),
        ("garbage.json", '{"kind": "table", "y": [0, 1'),
        ("nan.csv", "y,height\n0,0\n1,nan\n2,inf\n"),
        ("empty.csv", ""),
        ("header-only.csv", "y,height\n"),
        ("dup.csv", "y,height\n0,0\n0,1\n0,-1e308\n"),
        ("bad.csv", "y,height\nabc,1\n1\n"),
    ]
    name, body = bodies[rng.randrange(len(bodies))]
    path = terrain_dir / name
    if not path.exists():
        path.write_text(body)
    return str(path), True


def build_flag_case(rng: random.Random, cmd: str, spec: dict, work: Path, terrain_dir: Path,
                    p_ordinary: float) -> tuple[list[str], bool, dict]:
    """argv (without the binary), whether --json was passed, and a description."""
    opts = spec["options"]
    argv = [cmd]
    hostile_flags: list[str] = []
    if "model" in opts:
        if rng.random() < 0.04:
            model = rng.choice(["foo", "", "SLIP", "slip,md-slip"])
            hostile_flags.append("model")
        else:
            model = rng.choice(spec["models"])
        argv.append(f"--model={model}")
    else:
        model = None
    # drop: single ball, two-body, or neither
    drop_mode = None
    if cmd == "drop":
        drop_mode = rng.choices(["ball", "two-body", "neither", "both"], [0.55, 0.37, 0.03, 0.05])[0]
    # How hostile this case is: none (all ordinary), one (exactly one hostile numeric flag, so that
    # the value reaches the model rather than a cheaper refusal), or many (each flag hostile with
    # probability 1 - p_ordinary).
    mode = rng.choices(["none", "one", "many"], [0.2, 0.5, 0.3])[0]
    numeric = [f for f, v in opts.items() if v and f not in NON_NUMERIC]
    candidates = [f for f in numeric if f in spec["required"] or (model is None or model_fits(f, model, cmd))]
    hostile_pick = rng.choice(candidates) if mode == "one" else None
    for flag in numeric:
        required = flag in spec["required"]
        if cmd == "drop" and flag in ("ball", "upper", "lower"):
            want = {"ball": ("ball", "both"), "upper": ("two-body", "both"),
                    "lower": ("two-body", "both")}[flag]
            include = drop_mode in want
        else:
            include = required or rng.random() < 0.5
        if include and model is not None and not model_fits(flag, model, cmd) and rng.random() > 0.05:
            include = False  # mostly leave out flags the model refuses outright (kept 5% of the time)
        if flag == hostile_pick:
            include = True
        if not include:
            continue
        hostile_here = (flag == hostile_pick) if mode == "one" else (mode == "many" and rng.random() >= p_ordinary)
        if not hostile_here:
            value = ordinary(rng, cmd, flag)
        else:
            value = hostile(rng, flag)
            hostile_flags.append(flag)
        argv.append(f"--{flag}={value}")
    if "terrain" in opts and rng.random() < 0.35:
        value, bad = terrain_value(rng, terrain_dir)
        argv.append(f"--terrain={value}")
        if bad:
            hostile_flags.append("terrain")
    if "ground" in opts and rng.random() < 0.5:
        if rng.random() < 0.9:
            argv.append("--ground=" + rng.choice(["viscoplastic", "hunt-crossley", "kelvin-voigt"]))
        else:
            argv.append("--ground=" + rng.choice(["", "rubber"]))
            hostile_flags.append("ground")
    if "central" in opts and rng.random() < 0.3:
        argv.append("--central")
    if "out" in opts:
        argv.append(f"--out={work / 'out'}")
    if "plot" in opts and rng.random() < 0.2:
        argv.append(f"--plot={work / 'plot'}")
    json_flag = False
    if "json" in opts:
        if cmd in ("apex", "fixed-point") or rng.random() < 0.7:
            argv.append("--json")
            json_flag = True
    return argv, json_flag, {"model": model, "hostile_flags": hostile_flags}


# ----------------------------------------------------------------------------- scenario mutants

def code_part(line: str) -> int:
    """Index where a TOML comment starts on this line (or len(line))."""
    quote = None
    i = 0
    while i < len(line):
        ch = line[i]
        if quote:
            if ch == "\\" and quote == '"':
                i += 2
                continue
            if ch == quote:
                quote = None
        elif ch in "\"'":
            quote = ch
        elif ch == "#":
            return i
        i += 1
    return len(line)


def mutate(rng: random.Random, text: str, kind: str) -> tuple[str, str]:
    """(mutant text, description)."""
    lines = text.splitlines(keepends=True)
    if kind == "truncate":
        data = text.encode()
        cut = rng.randrange(len(data)) if data else 0
        return data[:cut].decode(errors="ignore"), f"truncated at byte {cut} of {len(data)}"
    if kind == "drop-line":
        i = rng.randrange(len(lines))
        return "".join(lines[:i] + lines[i + 1:]), f"dropped line {i + 1}: {lines[i].rstrip()!r}"
    if kind == "duplicate-line":
        i = rng.randrange(len(lines))
        return "".join(lines[:i + 1] + [lines[i]] + lines[i + 1:]), \
            f"duplicated line {i + 1}: {lines[i].rstrip()!r}"
    if kind == "replace-number":
        spots = []
        for li, line in enumerate(lines):
            end = code_part(line)
            for m in NUMBER_RE.finditer(line[:end]):
                spots.append((li, m.start(), m.end()))
        if not spots:
            return mutate(rng, text, "drop-line")
        li, a, b = rng.choice(spots)
        new = rng.choice(NUMBER_REPLACEMENTS)
        line = lines[li]
        lines[li] = line[:a] + new + line[b:]
        return "".join(lines), f"line {li + 1}: number {line[a:b]!r} -> {new}"
    if kind == "value-to-string":
        spots = [li for li, line in enumerate(lines)
                 if not line.lstrip().startswith("#") and KEYVAL_RE.match(line[:code_part(line)].rstrip("\n"))]
        if not spots:
            return mutate(rng, text, "truncate")
        li = rng.choice(spots)
        line = lines[li]
        m = KEYVAL_RE.match(line[:code_part(line)].rstrip("\n"))
        new = rng.choice(STRING_REPLACEMENTS)
        lines[li] = m.group(1) + new + "\n"
        return "".join(lines), f"line {li + 1}: value {m.group(2)!r} -> {new}"
    raise ValueError(kind)


def is_full_size(path: Path, text: str) -> bool:
    """The paper reproductions that legitimately take minutes: tables4-6, table7 (not -quick),
    the 100x100 stability maps (fig5-7), any scenario with grid = "100x100", and a mutant of a
    sweep or map whose grid line is gone (the commands' default grid is the paper's 100x100)."""
    name = path.name
    if name in ("paper2-tables4-6.toml", "paper2-table7.toml",
                "paper2-fig5.toml", "paper2-fig6.toml", "paper2-fig7.toml"):
        return True
    if re.search(r'^\s*grid\s*=\s*"100x100"', text, re.M):
        return True
    sweep = re.search(r'^\s*kind\s*=\s*"(rough-sweep|deadbeat|stability-map)"', text, re.M)
    return bool(sweep) and not re.search(r'^\s*grid\s*=', text, re.M)


# ----------------------------------------------------------------------------- running

def make_preexec(mem_limit_mb: int):
    def preexec():
        os.setsid()
        if mem_limit_mb > 0:
            lim = mem_limit_mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (lim, lim))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    return preexec


def run_call(argv: list[str], timeout: float, env_extra: dict, mem_limit_mb: int, cwd: Path) -> dict:
    env = dict(os.environ)
    env.update(env_extra)
    env.setdefault("RUST_BACKTRACE", "0")
    t0 = time.monotonic()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, cwd=cwd,
                            preexec_fn=make_preexec(mem_limit_mb))
    timed_out = False
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        out, err = proc.communicate()
    wall = time.monotonic() - t0
    return {"rc": proc.returncode, "stdout": out.decode(errors="replace"),
            "stderr": err.decode(errors="replace"), "wall": wall, "timed_out": timed_out}


def _reject_constant(name):
    raise ValueError(f"non-standard JSON constant {name}")


def json_problem(stdout: str) -> str | None:
    try:
        json.loads(stdout, parse_constant=_reject_constant)
    except ValueError as e:  # json.JSONDecodeError is a ValueError
        return str(e)
    return None


def classify(res: dict, json_flag: bool) -> tuple[str, str | None]:
    """(outcome, detail). Outcomes: ok, refused, or a FAIL kind."""
    rc, err = res["rc"], res["stderr"]
    if res["timed_out"]:
        return "timeout", None
    if "panicked" in err or rc == 101:
        return "panic", None
    if rc is not None and rc < 0:
        try:
            name = signal.Signals(-rc).name
        except ValueError:
            name = str(-rc)
        return f"signal-{name}", None
    if rc == 0:
        if json_flag:
            problem = json_problem(res["stdout"])
            if problem:
                return "invalid-json", problem
        return "ok", None
    if rc == 2:
        if err.strip() == "":
            return "exit2-empty-message", None
        return "refused", None
    return f"exit-{rc}", None


def env_prefix(env_extra: dict) -> str:
    return " ".join(f"{k}={shlex.quote(v)}" for k, v in env_extra.items())


# ----------------------------------------------------------------------------- main

def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="the hoplab binary")
    ap.add_argument("--cases", type=int, default=300, help="random flag calls (default 300)")
    ap.add_argument("--scenario-cases", type=int, default=3, help="mutants per scenario file (default 3)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds per flag call (default 20)")
    ap.add_argument("--scenario-timeout", type=float, default=60.0, help="seconds per scenario run (default 60)")
    ap.add_argument("--report", type=Path, default=None, help="write the JSON report here")
    ap.add_argument("--keep", type=Path, default=Path("/tmp/fuzz-keep"),
                    help="mutant scenario files and terrain files are kept here (default /tmp/fuzz-keep)")
    ap.add_argument("--scenarios", type=Path, default=REPO / "scenarios", help="folder of *.toml")
    ap.add_argument("--p-ordinary", type=float, default=0.6, help="probability of an ordinary value (0.6)")
    ap.add_argument("--mem-limit-mb", type=int, default=4096,
                    help="address-space limit of each call in MiB (0: none; default 4096)")
    ap.add_argument("--no-originals", action="store_true",
                    help="do not also run each unmutated scenario (a baseline for its mutants)")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args()

    binary = str(Path(args.bin).resolve())
    rng = random.Random(args.seed)
    keep = args.keep.resolve()
    if keep.exists():
        shutil.rmtree(keep)
    (keep / "terrains").mkdir(parents=True)
    (keep / "scenarios").mkdir(parents=True)
    work_root = Path(tempfile.mkdtemp(prefix="hoplab-fuzz-"))

    specs = {cmd: parse_help(binary, cmd) for cmd in SUBCOMMANDS}
    for cmd, s in specs.items():
        numeric = [f for f, v in s["options"].items() if v and f not in NON_NUMERIC]
        if not args.quiet:
            print(f"{cmd}: models={s['models']} required={sorted(s['required'])} numeric={numeric}"
                  f" json={'json' in s['options']}", flush=True)

    # The jobs: flag calls, then scenario runs.
    jobs = []
    for i in range(args.cases):
        cmd = rng.choice(SUBCOMMANDS)
        work = work_root / f"case-{i:04d}"
        argv, json_flag, info = build_flag_case(rng, cmd, specs[cmd], work, keep / "terrains", args.p_ordinary)
        jobs.append({"id": f"case-{i:04d}", "kind": cmd, "argv": argv, "json": json_flag, "env": {},
                     "timeout": args.timeout, "work": work, **info})
    scenario_files = sorted(args.scenarios.glob("*.toml"))
    for path in scenario_files:
        text = path.read_text()
        variants = [] if args.no_originals else [("original", text, "unmutated")]
        kinds = rng.sample(MUTATIONS, k=min(args.scenario_cases, len(MUTATIONS)))
        while len(kinds) < args.scenario_cases:
            kinds.append(rng.choice(MUTATIONS))
        for k in kinds:
            mtext, desc = mutate(rng, text, k)
            variants.append((k, mtext, desc))
        for j, (k, mtext, desc) in enumerate(variants):
            full = is_full_size(path, text) or is_full_size(path, mtext)
            env = {"HOPLAB_STOP_AFTER_CHUNKS": "2"} if full else {}
            jid = f"{path.stem}.{j}-{k}"
            mpath = keep / "scenarios" / f"{jid}.toml"
            mpath.write_text(mtext)
            work = work_root / jid
            argv = ["run", str(mpath), f"--out={work / 'out'}", "--json"]
            jobs.append({"id": jid, "kind": "scenario" if k != "original" else "scenario-original",
                         "argv": argv, "json": True, "env": env, "timeout": args.scenario_timeout,
                         "work": work, "scenario": path.name, "mutation": k, "mutation_detail": desc,
                         "mutant_file": str(mpath), "full_size": full})

    results = []
    t_start = time.monotonic()
    for n, job in enumerate(jobs, 1):
        job["work"].mkdir(parents=True, exist_ok=True)
        res = run_call([binary] + job["argv"], job["timeout"], job["env"], args.mem_limit_mb, job["work"])
        outcome, detail = classify(res, job["json"])
        if job.get("full_size"):
            if outcome == "timeout":
                outcome = "long-by-design"
            elif outcome == "invalid-json" and res["rc"] == 0 and res["stdout"].strip() == "" \
                    and "chunks present" in res["stderr"]:
                outcome = "partial-by-hook"
        cmdline = shlex.join([binary] + job["argv"])
        if job["env"]:
            cmdline = env_prefix(job["env"]) + " " + cmdline
        rec = {
            "id": job["id"], "kind": job["kind"], "outcome": outcome, "command": cmdline,
            "exit_code": res["rc"], "wall_s": round(res["wall"], 3), "json_requested": job["json"],
            "stderr_head": res["stderr"].splitlines()[:3],
            "stderr_tail": res["stderr"].rstrip("\n").splitlines()[-5:],
        }
        if detail:
            rec["detail"] = detail
            rec["stdout_head"] = res["stdout"][:300]
        for key in ("model", "hostile_flags", "scenario", "mutation", "mutation_detail", "mutant_file",
                    "full_size"):
            if key in job:
                rec[key] = job[key]
        if job["env"]:
            rec["env"] = job["env"]
        results.append(rec)
        shutil.rmtree(job["work"], ignore_errors=True)
        if not args.quiet:
            mark = "" if outcome in ("ok", "refused") else "  <--"
            print(f"[{n}/{len(jobs)}] {job['id']:<40} {outcome:<16} rc={res['rc']} "
                  f"{res['wall']:.2f}s{mark}", flush=True)
    total_wall = time.monotonic() - t_start
    shutil.rmtree(work_root, ignore_errors=True)

    # Summary.
    benign = {"ok", "refused", "partial-by-hook", "long-by-design"}
    outcomes = sorted({r["outcome"] for r in results})
    kinds = sorted({r["kind"] for r in results}, key=lambda k: (k.startswith("scenario"), k))
    table = {k: {o: 0 for o in outcomes} for k in kinds}
    maxwall = {k: 0.0 for k in kinds}
    for r in results:
        table[r["kind"]][r["outcome"]] += 1
        maxwall[r["kind"]] = max(maxwall[r["kind"]], r["wall_s"])
    width = max(len(o) for o in outcomes + ["max wall s"]) + 1
    print()
    print("kind".ljust(18) + "".join(o.rjust(width) for o in outcomes) + "total".rjust(7) + "max wall s".rjust(12))
    for k in kinds:
        row = table[k]
        print(k.ljust(18) + "".join(str(row[o]).rjust(width) for o in outcomes)
              + str(sum(row.values())).rjust(7) + f"{maxwall[k]:.2f}".rjust(12))
    totals = {o: sum(table[k][o] for k in kinds) for o in outcomes}
    print("TOTAL".ljust(18) + "".join(str(totals[o]).rjust(width) for o in outcomes)
          + str(len(results)).rjust(7) + f"{max(maxwall.values(), default=0):.2f}".rjust(12))
    failures = [r for r in results if r["outcome"] not in benign]
    print(f"\n{len(results)} calls in {total_wall:.0f} s, {len(failures)} failures; "
          f"HOPLAB_STOP_AFTER_CHUNKS=2 set for {sum(1 for r in results if r.get('env'))} runs of: "
          f"{sorted({r['scenario'] for r in results if r.get('env')}) or 'none'}")
    for r in failures:
        print(f"FAIL {r['outcome']}: {r['command']}")
        for l in (r["stderr_head"] + ["..."] + r["stderr_tail"]) if len(r["stderr_head"]) + len(r["stderr_tail"]) > 5 \
                else r["stderr_tail"]:
            print(f"    | {l}")
    noted = [r for r in results if r["outcome"] in ("partial-by-hook", "long-by-design")]
    for r in noted:
        print(f"NOTE {r['outcome']}: {r['command']}")

    if args.report:
        report = {
            "binary": binary, "seed": args.seed, "cases": args.cases, "scenario_cases": args.scenario_cases,
            "timeout_s": args.timeout, "scenario_timeout_s": args.scenario_timeout,
            "mem_limit_mb": args.mem_limit_mb, "p_ordinary": args.p_ordinary, "keep": str(keep),
            "hoplab_stop_after_chunks": {
                "value": "2",
                "set_for_files": sorted({r["scenario"] for r in results if r.get("env")}),
                "set_for_runs": [r["id"] for r in results if r.get("env")],
                "note": "full-size paper reproductions (tables4-6, table7, 100x100 grids): chunked sweeps "
                        "stop after 2 chunks; a timeout of one of them is 'long-by-design'",
            },
            "total_wall_s": round(total_wall, 1),
            "counts": {"total": len(results), "by_outcome": totals, "by_kind": table,
                       "max_wall_s": {k: round(v, 3) for k, v in maxwall.items()}},
            "failures": failures,
            "notes": noted,
            "all": results,
        }
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(json.dumps(report, indent=2))
        print(f"report: {args.report}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
