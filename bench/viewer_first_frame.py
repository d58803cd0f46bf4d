#!/usr/bin/env python3
"""First frame of viewer.html files in headless Chromium (SwiftShader WebGL), network offline.

    viewer_first_frame.py [--repeat N] FILE.html [FILE.html ...]

Per file and run: the wall time from starting Chromium to the viewer's first frame, the
page's own clock (performance.now(), from navigation start) at the end of its first frame
(after gl.finish()), with where the page spent it, the CPU seconds all of Chromium's
processes used until then (less sensitive to a loaded machine than wall times), and the
machine's load average. Prints a Markdown table (best and median
of N runs). Exit 77 when Chromium is absent.
"""
import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import chromium_cdp  # noqa: E402


def one_run(chromium, path):
    t0 = time.monotonic()
    with chromium_cdp.Browser(chromium, 1600, 1000) as browser:
        started = time.monotonic() - t0
        page = browser.open("file://" + os.path.abspath(path))
        state = page.wait_ready(timeout=120)
        wall = time.monotonic() - t0
        cpu = browser.cpu_seconds()
        if state is not True or page.problems:
            raise SystemExit(f"{path}: viewer not ready ({state}), problems: {page.problems}")
        first = page.evaluate("window.uavrhcViewer.firstFrameMs") / 1000.0
        marks = page.evaluate("window.uavrhcViewer.timings")
        return {"wall": wall, "first": first, "marks": marks, "launch": started, "cpu": cpu}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("files", nargs="+")
    args = ap.parse_args()
    chromium = chromium_cdp.find_chromium()
    if chromium is None:
        print("viewer_first_frame: chromium not found: first-frame times skipped")
        return 77
    print("| file | MB | runs | page first frame s (best / median) | Chromium start to "
          "first frame s (best / median) | Chromium CPU s to first frame (median) | page: "
          "three.js parsed / WebGL context / geometry / shaders / frame, s (median run) | "
          "load average |")
    print("|---|---|---|---|---|---|---|---|")
    for path in args.files:
        runs = [one_run(chromium, path) for _ in range(args.repeat)]
        firsts = sorted(r["first"] for r in runs)
        walls = sorted(r["wall"] for r in runs)
        runs.sort(key=lambda r: r["first"])
        if not runs:
            continue
        mid = runs[len(runs) // 2]["marks"]
        stages = " / ".join(f"{mid[k] / 1000:.2f}" for k in ("script", "webgl", "geometry",
                                                             "compile", "frame"))
        print(f"| {os.path.basename(os.path.dirname(path)) or path}/{os.path.basename(path)} | "
              f"{os.path.getsize(path) / 1e6:.2f} | {len(runs)} | {firsts[0]:.2f} / "
              f"{statistics.median(firsts):.2f} | {walls[0]:.2f} / {statistics.median(walls):.2f} | "
              f"{statistics.median(r['cpu'] for r in runs):.2f} | {stages} | "
              f"{os.getloadavg()[0]:.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
