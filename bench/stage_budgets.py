#!/usr/bin/env python3
"""Time and memory of the app's stages at their caps (issue 34; README, Hardening): the viewer,
`sweep plan` and `sweep collect`. Inputs are made here, at (or just under) each documented cap;
every stage runs under /usr/bin/time -v.

Usage: bench/stage_budgets.py [path/to/uavrhc] [--keep]   (default build/app/uavrhc)
Prints a Markdown table: stage, input, exit status, wall s, peak RSS MB, output size. Takes a
few minutes and about 3 GB of disk (the collect case's database holds 10^7 solves).
"""
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile

args = [a for a in sys.argv[1:] if not a.startswith("--")]
UAVRHC = os.path.abspath(args[0] if args else "build/app/uavrhc")
SCENE_ONE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenes",
                         "paper_scene_one.json")
work = tempfile.mkdtemp(prefix="uavrhc_budgets_")
rows = []


def timed(stage, what, argv, output=None):
    r = subprocess.run(["/usr/bin/time", "-v"] + argv, capture_output=True, text=True)
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", r.stderr).group(1)
    parts = [float(p) for p in wall.split(":")]
    seconds = sum(p * 60 ** i for i, p in enumerate(reversed(parts)))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr).group(1))
    size = ""
    if output and os.path.exists(output):
        total = os.path.getsize(output) if os.path.isfile(output) else sum(
            os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(output) for f in fs)
        size = f"{total / 1e6:.1f} MB"
    if r.returncode != 0:
        print(r.stderr[-2000:], file=sys.stderr)
    rows.append((stage, what, r.returncode, f"{seconds:.2f}", f"{rss / 1024:.0f}", size))


# ---- The viewer at its caps: 199,998 triangles, 240,024 path samples in 24 paths ----------
n = 199986  # + the block's 12
stl = bytearray(80) + struct.pack("<I", n)
for i in range(n):
    x = 45.0 + 10.0 * i / n
    stl += struct.pack("<12fH", 0, 0, 1, x, 45, 30, x + 10.0 / n, 45, 30, x, 55, 30, 0)
with open(os.path.join(work, "many.stl"), "wb") as f:
    f.write(stl)
scene = {"map": {"min": [0, 0, 0], "max": [100, 100, 50]},
         "buildings": [{"name": "block", "box": {"min": [45, 45, 0], "max": [55, 55, 30]}},
                       {"mesh": "many.stl"}],
         "start": {"position": [10, 50, 10]}, "goal": {"position": [90, 50, 10]}}
scene_file = os.path.join(work, "capped.json")
with open(scene_file, "w") as f:
    json.dump(scene, f)
trajectories = []
for p in range(24):  # a hover of 10,001 samples each (the longest a run flies)
    folder = os.path.join(work, f"path{p:02d}")
    os.makedirs(folder)
    t = os.path.join(folder, "trajectory.csv")
    with open(t, "w") as f:
        f.write("k,t,x,y,z,vx,vy,vz,ax,ay,az\n")
        f.writelines(f"{k},{k},10,{20 + 2 * p},10,0,0,0,0,0,0\n" for k in range(10001))
    trajectories.append(t)
html = os.path.join(work, "capped.html")
timed("viewer (`view`)", "199,998 triangles, 24 paths of 10,001 samples",
      [UAVRHC, "view", scene_file] + trajectories + ["--out", html], html)

# ---- sweep plan at 100,000 runs (100 horizons x 1,000 override values) ---------------------
spec = os.path.join(work, "huge.json")
with open(spec, "w") as f:
    json.dump({"scenes": [os.path.abspath(SCENE_ONE)],
               "strategies": [{"strategy": "fixed", "horizon": list(range(1, 101))}],
               "overrides": {"planner": {"time_limit_s": [1 + i / 1000 for i in range(1000)]}}}, f)
sweep = os.path.join(work, "sweep")
timed("sweep plan", "100,000 runs (no pairs)", [UAVRHC, "sweep", "plan", spec, "--out", sweep,
                                                "--quiet"], sweep)
pairs_spec = os.path.join(work, "pairs.json")
with open(pairs_spec, "w") as f:
    json.dump({"scenes": [os.path.abspath(SCENE_ONE)], "pairs": {"count": 10000, "seed": 3},
               "strategies": [{"strategy": "fixed", "horizon": list(range(5, 15))}]}, f)
timed("sweep plan", "10,000 drawn pairs x 10 methods", [UAVRHC, "sweep", "plan", pairs_spec,
                                                        "--out", os.path.join(work, "pairs"),
                                                        "--quiet"], os.path.join(work, "pairs"))

# ---- sweep collect at 10^7 solves: 100,000 runs, each with a 100-row steps.csv -------------
# One real run's files, linked (symbolic: ext4 allows 65,000 hard links) into every run's
# folder (the readers see 100,000 folders).
one = os.path.join(work, "one")
subprocess.run([UAVRHC, "run", SCENE_ONE, "--strategy", "fixed", "--horizon", "8",
                "--no-render", "--no-viewer", "--quiet", "--out", one], check=True)
steps = open(os.path.join(one, "steps.csv")).read().splitlines()
with open(os.path.join(one, "steps.csv"), "w") as f:
    f.write("\n".join([steps[0]] + [steps[1 + i % (len(steps) - 1)] for i in range(100)]) + "\n")
with open(os.path.join(one, "outcome.json"), "w") as f:
    f.write('{"status": "ok", "exit_status": 0, "wall_s": 0.5}\n')
plan = json.load(open(os.path.join(sweep, "runs.json")))
for r in plan["runs"]:
    d = os.path.join(sweep, "runs", r["id"])
    os.makedirs(d)
    for name in ("outcome.json", "summary.json", "steps.csv", "trajectory.csv"):
        os.symlink(os.path.join(one, name), os.path.join(d, name))
timed("sweep collect", "100,000 runs, 10^7 solves, --no-render",
      [UAVRHC, "sweep", "collect", sweep, "--no-render", "--quiet"],
      os.path.join(sweep, "results.sqlite"))
os.remove(os.path.join(sweep, "results.sqlite"))
timed("sweep collect", "the same with its figures",
      [UAVRHC, "sweep", "collect", sweep, "--quiet"], os.path.join(sweep, "figures"))

# ---- sweep collect with figures: 40 methods (the most a figure shows), 4 x 10^6 solves --------
spec40 = os.path.join(work, "forty.json")
with open(spec40, "w") as f:
    json.dump({"scenes": [os.path.abspath(SCENE_ONE)], "repeat": 1000,
               "strategies": [{"strategy": "fixed", "horizon": list(range(1, 41))}]}, f)
sweep40 = os.path.join(work, "sweep40")
subprocess.run([UAVRHC, "sweep", "plan", spec40, "--out", sweep40, "--quiet"], check=True)
for r in json.load(open(os.path.join(sweep40, "runs.json")))["runs"]:
    d = os.path.join(sweep40, "runs", r["id"])
    os.makedirs(d)
    for name in ("outcome.json", "summary.json", "steps.csv", "trajectory.csv"):
        os.symlink(os.path.join(one, name), os.path.join(d, name))
timed("sweep collect", "40,000 runs of 40 methods, 4 x 10^6 solves, with its figures",
      [UAVRHC, "sweep", "collect", sweep40, "--quiet"], os.path.join(sweep40, "figures"))

print("| stage | input | exit | wall s | peak RSS MB | output |")
print("|---|---|---|---|---|---|")
for row in rows:
    print("| " + " | ".join(str(c) for c in row) + " |")
if "--keep" not in sys.argv:
    shutil.rmtree(work)
else:
    print(f"\ninputs and outputs kept in {work}")
