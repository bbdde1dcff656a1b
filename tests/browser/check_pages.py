#!/usr/bin/env python3
"""Animation pages in a real browser (headless Chromium): each kind of page hoplab writes is
rendered at virtual times 0.3 s and 2.5 s (2.0 s or 3.0 s when Chromium prints no DOM at 2.5 s). A page fails if it refers to anything outside
itself (src/href), if the browser reports a script error, if a screenshot is blank (almost all
one colour), or if the two screenshots and frames are the same (it does not play on load).

    python3 tests/browser/check_pages.py --bin target/release/hoplab [--chromium chromium] [--out DIR]

Exit 0 when every page passes; 1 otherwise; 3 when no Chromium is found (CI prints a skip).
"""
import argparse
import os
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import zlib

# A call takes 2-3 s here; now and then a screenshot call never returns (Chromium waits for a
# frame after the virtual-time budget runs out). Such a call is killed and tried again.
CALL_TIMEOUT_S = 30
SCREENSHOT_ATTEMPTS = 5

PAGES = [
    ("slip trajectory", ["trajectory", "--model", "slip", "--z", "1.02", "--vy", "2.3",
                         "--theta", "0.4349372362269446", "--strides", "6"]),
    ("td-slip on terrain 3", ["trajectory", "--model", "td-slip", "--z", "1.5", "--vy", "3.2",
                              "--theta", "0.45", "--alpha", "0.3", "--terrain", "3", "--strides", "4"]),
    ("monopod, paper 1 Fig. 10", ["run", "scenarios/paper1-fig10.toml"]),
    ("drops, paper 1 Fig. 4", ["run", "scenarios/paper1-fig4.toml"]),
    ("apex scenario, paper 2 Fig. 2", ["run", "scenarios/paper2-fig2.toml"]),
    ("stick-slip block, paper 1 eq. 23", ["run", "scenarios/friction-block.toml"]),
    ("vertical hopper on its crater", ["run", "scenarios/hopper-10s.toml"]),
]


def png_pixels(path):
    """Decodes an 8-bit RGB/RGBA, non-interlaced PNG (what Chromium writes): (w, h, rows)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, w = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0, (depth, colour, interlace)
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride, rows, prev = w * bpp, [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def content(path):
    """(distinct colours, share of non-white pixels) of a screenshot, on every 4th pixel."""
    w, h, bpp, rows = png_pixels(path)
    colours, dark, n = set(), 0, 0
    for y in range(0, h, 4):
        r = rows[y]
        for x in range(0, w, 4):
            px = r[x * bpp:x * bpp + 3]
            colours.add(px)
            dark += px != b"\xff\xff\xff"
            n += 1
    return len(colours), dark / n


def chrome(binary, url, budget_ms, extra):
    """One headless Chromium call on a profile of its own: a browser left over from the call
    before holds the default profile's lock, and a second one would hand its work to it and
    print nothing (seen on CI as a page that 'did not draw')."""
    # A Chromium child can still be writing into the profile as the call returns: cleaning it
    # up is best effort.
    with tempfile.TemporaryDirectory(prefix="hoplab-chromium-", ignore_cleanup_errors=True) as profile:
        cmd = [binary, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
               "--no-first-run", "--no-default-browser-check", f"--user-data-dir={profile}",
               "--window-size=1000,700", f"--virtual-time-budget={budget_ms}",
               "--enable-logging=stderr", "--v=0"] + extra + [url]
        # Output goes to files and the call runs in a session of its own: a hung call (see
        # CALL_TIMEOUT_S; seen on CI as three 180 s calls and no screenshot) is killed with all
        # its helper processes, which would otherwise hold pipes and the profile.
        with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
            proc = subprocess.Popen(cmd, stdout=out, stderr=err, start_new_session=True)
            try:
                rc = proc.wait(timeout=CALL_TIMEOUT_S)
            except subprocess.TimeoutExpired:
                rc = -1
            try:
                os.killpg(proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            proc.wait()
            out.seek(0)
            err.seek(0)
            stderr = err.read() + ("" if rc != -1 else f"\ntimed out after {CALL_TIMEOUT_S} s")
            return subprocess.CompletedProcess(cmd, rc, out.read(), stderr)


def frame_of(browser, url, budget_ms, attempts=3):
    """The frame drawn at a virtual time, with the DOM call; retried when Chromium prints no
    DOM (a failed browser start, not a page fault). The last call's diagnostics go with a None."""
    for _ in range(attempts):
        dom = chrome(browser, url, budget_ms, ["--dump-dom"])
        m = re.search(r'data-frame="(\d+)"', dom.stdout)
        if m or "<body" in dom.stdout:
            return (int(m.group(1)) if m else None), dom
    return None, dom


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--chromium", default=None)
    ap.add_argument("--out", default=None, help="keep the pages and screenshots here")
    a = ap.parse_args()
    browser = a.chromium or next((shutil.which(b) for b in ("chromium", "chromium-browser", "google-chrome")
                                  if shutil.which(b)), None)
    if not browser:
        print("no Chromium found: the browser tests are skipped")
        return 3
    out = a.out or tempfile.mkdtemp(prefix="hoplab-pages-")
    failures = 0
    for k, (name, args) in enumerate(PAGES):
        d = os.path.join(out, f"page{k}")
        os.makedirs(d, exist_ok=True)
        r = subprocess.run([a.bin] + args + ["--out", d], capture_output=True, text=True)
        page = os.path.join(d, "animation.html")
        problems = []
        if r.returncode != 0 or not os.path.exists(page):
            problems.append(f"hoplab exited {r.returncode} without a page: {r.stderr.strip()[:300]}")
        else:
            html = open(page, encoding="utf-8").read()
            refs = re.findall(r"""\b(?:src|href)\s*=""", html)
            if refs:
                problems.append(f"{len(refs)} external src/href")
            url = "file://" + os.path.abspath(page)
            frames, shots = [], []
            for t in (300, 2500):
                frame, dom = frame_of(browser, url, t)
                if frame is None and t > 300:
                    # A late frame the browser did not print: the same question ("has it moved on?")
                    # asked at two other virtual times before calling the page broken.
                    for alt in (2000, 3000):
                        frame, dom = frame_of(browser, url, alt)
                        if frame is not None:
                            print(f"     (no DOM at {t} ms; the late frame is the one at {alt} ms)")
                            t = alt
                            break
                frames.append(frame)
                if frame is None:
                    tail = " | ".join(dom.stderr.strip().splitlines()[-3:])[:400]
                    problems.append(f"no frame at {t} ms: Chromium exited {dom.returncode}, "
                                    f"{len(dom.stdout)} bytes of DOM; stderr: {tail}")
                err = re.search(r'<div id="error">([^<]*)</div>', dom.stdout)
                if err and err.group(1).strip():
                    problems.append(f"page error at {t} ms: {err.group(1).strip()}")
                logs = [l for l in dom.stderr.splitlines() if "CONSOLE" in l and ("Uncaught" in l or "Error" in l)]
                if logs:
                    problems.append(f"console at {t} ms: {logs[0][:300]}")
                shot = os.path.join(d, f"screenshot-{t}ms.png")
                for _ in range(SCREENSHOT_ATTEMPTS):
                    chrome(browser, url, t, [f"--screenshot={shot}"])
                    if os.path.exists(shot):
                        break
                if not os.path.exists(shot):
                    problems.append(f"no screenshot at {t} ms")
                    continue
                shots.append(shot)
                colours, ink = content(shot)
                if colours < 20 or ink < 0.03:
                    problems.append(f"blank at {t} ms: {colours} colours, {100 * ink:.1f}% non-white")
            if None in frames:
                problems.append(f"the page did not draw (frames {frames})")
            elif frames[0] == frames[1]:
                problems.append(f"it does not play: frame {frames[0]} at 0.3 s and at 2.5 s")
            if len(shots) == 2 and open(shots[0], "rb").read() == open(shots[1], "rb").read():
                problems.append("the screenshots at 0.3 s and 2.5 s are identical")
        status = "ok" if not problems else "FAIL"
        print(f"{status:4} {name}: {page}" + ("" if not problems else "\n     " + "\n     ".join(problems)))
        if not problems:
            print(f"     frames {frames[0]} -> {frames[1]}, screenshots in {d}")
        failures += bool(problems)
    print(f"{len(PAGES) - failures} of {len(PAGES)} pages passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
