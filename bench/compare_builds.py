#!/usr/bin/env python3
"""Two builds side by side in one run: planner_bench's Table 2 and solver sections.

    bench/compare_builds.py BASE_BUILD NEW_BUILD [--rounds 3] [--out DIR]

Runs `planner_bench --only table2` and `--only solver --quick` of each build in turn, round
after round (A B, B A, A B, ...: the order alternates so that a drift of the machine's load
falls on both), and prints one Markdown row per Table 2 row and per solver case: the median
over the rounds of each build's solve seconds and CBC CPU seconds, and the ratio new / base.
Wall time on a shared machine says little; CPU seconds say what the solves cost. The
trajectories are compared too: a row whose cost or arrival differs between the builds is
marked (the change was meant to leave results alone).
"""
import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path


def run(build: Path, section: str, out: Path, quick: bool) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    cmd = [str(build / "bench" / "planner_bench"), "--only", section, "--out", str(out)]
    if quick:
        cmd.append("--quick")
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out / "bench.json", encoding="utf-8") as f:
        return json.load(f)


def table2_rows(j: dict) -> dict:
    rows = {}
    for r in j["table2"]:
        key = f'{r["scene"]} {r["avoidance"]} {r["strategy"]} {r["horizon"]}'
        rows[key] = (r["total_solve_s"], r["total_cpu_s"], (r["cost"], r["arrival_step"]))
    return rows


def solver_rows(j: dict) -> dict:
    s = j["solver"]
    rows = {}
    for r in s["receding"]:
        rows["receding N=8, " + r["mode"]] = (r["sum_wall_s"], r["sum_cpu_s"], r["same_trajectory"])
    for r in s.get("cold_start", []):  # absent before issue 31
        rows["full cold start, " + r["case"]] = (r["total_s"], r["cpu_s"], None)
    return rows


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("base", type=Path)
    p.add_argument("new", type=Path)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--out", type=Path, default=Path("output/bench/compare_builds"))
    a = p.parse_args()
    if a.rounds < 1:
        p.error("--rounds: expected at least 1")
    got = {"base": [], "new": []}
    for i in range(a.rounds):
        order = ["base", "new"] if i % 2 == 0 else ["new", "base"]
        for which in order:
            build = a.base if which == "base" else a.new
            t2 = run(build, "table2", a.out / f"{which}{i}_table2", False)
            sv = run(build, "solver", a.out / f"{which}{i}_solver", True)
            rows = table2_rows(t2)
            rows.update(solver_rows(sv))
            got[which].append(rows)
        print(f"round {i + 1} of {a.rounds} done", file=sys.stderr)

    print(f"| row | base solve (s) | new solve (s) | new / base | base CPU (s) | new CPU (s) "
          f"| new / base | same result |\n|---|---|---|---|---|---|---|---|")
    ratios = []
    for key in dict.fromkeys([*got["base"][0], *got["new"][0]]):
        if any(key not in r for r in got["new"] + got["base"]):
            side = "new" if key in got["new"][0] else "base"
            print(f"| {key} | (only in the {side} build) |||||||")
            continue
        bw = statistics.median(r[key][0] for r in got["base"])
        nw = statistics.median(r[key][0] for r in got["new"])
        bc = statistics.median(r[key][1] for r in got["base"])
        nc = statistics.median(r[key][1] for r in got["new"])
        same = got["base"][0][key][2] == got["new"][0][key][2]
        cpu_ratio = nc / bc if bc > 0 else float("nan")
        ratios.append(cpu_ratio)
        print(f"| {key} | {bw:.3f} | {nw:.3f} | {nw / bw if bw > 0 else float('nan'):.3f} "
              f"| {bc:.3f} | {nc:.3f} | {cpu_ratio:.3f} | {'yes' if same else 'NO'} |")
    if ratios:
        print(f"\nMedian CPU ratio new / base over {len(ratios)} rows: "
              f"{statistics.median(ratios):.3f} ({a.rounds} rounds, medians per row)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
