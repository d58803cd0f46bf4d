#!/usr/bin/env python3
"""The city bench's flights of two builds, flight by flight (issue 31's check).

    bench/compare_city.py BASE_BENCH_JSON NEW_BENCH_JSON

Each file is a `planner_bench --only city --pairs 2 --out DIR` run's DIR/bench.json. A flight
where either build had a solve stopped by its time limit depends on the machine and is left out;
every other flight must arrive at the same step with the same solves (step, horizon, status,
binaries, rows). Reads both record formats (before and after the bench wrote through the app's
serializer). Exit 1 when a compared flight differs.
"""
import json
import sys

LIMITED = ("feasible_time_limit", "no_solution_time_limit")


def solves(r):
    if "steps" in r:  # the app's serializer: steps.csv's names
        return [(s["k"], s["horizon"], s["status"], s["binaries"], s["constraints"]) for s in r["steps"]]
    return [(s["k"], s["N"], s["status"], s["binaries"], s["rows"]) for s in r["solves"]]


def main() -> int:
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    base, new = (json.load(open(p, encoding="utf-8"))["city"] for p in sys.argv[1:])
    if len(base) != len(new):
        print(f"different flights: {len(base)} against {len(new)}")
        return 1
    same, left_out, differ = 0, 0, []
    for b, n in zip(base, new):
        if b["start"] != n["start"] or b["city"] != n["city"]:
            print("the two runs flew different pairs")
            return 1
        sb, sn = solves(b), solves(n)
        if any(s[2] in LIMITED for s in sb + sn):
            left_out += 1
            continue
        if (b["reached"], b["arrival_step"]) == (n["reached"], n["arrival_step"]) and sb == sn:
            same += 1
        else:
            differ.append(f"{b['city']} {b['strategy']}: M {b['arrival_step']} / {n['arrival_step']}")
    print(f"{same} flights identical, {len(differ)} differ, {left_out} left out (a solve at its limit)")
    for d in differ:
        print("  " + d)
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
