#!/usr/bin/env bash
# Sweep scaling (issue 14): the same planned grid run with 1 and then 2 local cores, side by
# side in one invocation; the database query time; the side-by-side table of uavrhc's
# strategies and OMPL's planners.
#   bench/sweep_bench.sh [BUILD_DIR] [OUT_DIR]      (env PAIRS=20, default the issue's grid)
# The grid: the three street tiles (Delft, Den Haag, Fuerth) x PAIRS seeded pairs x fixed
# N = 5, 8, 12, adaptive, OMPL RRT* and BIT* (1 s): PAIRS=20 gives 3 x 20 x 6 = 360 runs per
# core count (STRATEGIES='[...]' replaces the list). Wall time and the CPU seconds of the whole
# process tree (snakemake, the runs) are printed: on a shared machine the wall-time ratio says
# little, the CPU seconds say what the runs cost.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-output/bench/sweep}
pairs=${PAIRS:-20}
strategies=${STRATEGIES:-'[{"strategy": "fixed", "horizon": [5, 8, 12]}, {"strategy": "adaptive"}, {"strategy": "ompl", "planner": ["rrtstar", "bitstar"], "time": 1.0}]'}
uavrhc=$build/app/uavrhc
mkdir -p "$out"
spec=$out/spec.json
cat >"$spec" <<SPEC
{
  "name": "street-tiles",
  "scenes": ["$PWD/scenes/cities/delft_street.json", "$PWD/scenes/cities/denhaag_street.json",
             "$PWD/scenes/cities/fuerth_street.json"],
  "pairs": {"count": $pairs, "seed": 7, "min_distance": 0.3},
  "strategies": $strategies,
  "run_timeout_s": 600
}
SPEC
load0=$(cut -d' ' -f1-3 /proc/loadavg)
for cores in 1 2; do
  dir=$out/cores$cores
  rm -rf "$dir"
  "$uavrhc" sweep plan "$spec" --out "$dir" --quiet
  /usr/bin/time -f "%e %U %S" -o "$out/cores$cores.time" \
    "$uavrhc" sweep run "$dir" --cores "$cores" --no-render --quiet >"$out/cores$cores.log" 2>&1 || true
  read -r w u s <"$out/cores$cores.time"
  wall[$cores]=$w
  cpus[$cores]=$(awk -v a="$u" -v b="$s" 'BEGIN { printf "%.1f", a + b }')
  runs[$cores]=$(sqlite3 "$dir/results.sqlite" "SELECT COUNT(*) FROM runs WHERE status != 'missing'")
done
ratio=$(awk -v a="${wall[1]}" -v b="${wall[2]}" 'BEGIN { printf "%.2f", a / b }')
echo "load average before: $load0; after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "| cores | runs done | wall s | CPU s (user + sys, whole tree) |"
echo "|---|---|---|---|"
echo "| 1 | ${runs[1]} | ${wall[1]} | ${cpus[1]} |"
echo "| 2 | ${runs[2]} | ${wall[2]} | ${cpus[2]} |"
echo "speed-up 1 -> 2 cores: $ratio (linear: 2.00; within 10 %: >= 1.80)"
db=$out/cores2/results.sqlite
q="SELECT label, COUNT(*), SUM(reached), AVG(arrival_time_s), AVG(total_solve_s), SUM(collision_free) FROM runs GROUP BY label ORDER BY label;"
start=$(date +%s.%N)
sqlite3 "$db" "$q" >/dev/null
sqlite3 "$db" "SELECT r.label, COUNT(*), AVG(s.solve_s), MAX(s.solve_s) FROM solves s JOIN runs r ON r.id = s.run_id GROUP BY r.label;" >/dev/null
end=$(date +%s.%N)
echo "database: $(sqlite3 "$db" "SELECT COUNT(*) FROM runs") runs, $(sqlite3 "$db" "SELECT COUNT(*) FROM solves") solves; two GROUP BY queries (one joining solves) in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }') s (sqlite3 CLI, including its start)"
# The same queries on the database scaled to >= 1,000 runs (every row copied with a suffixed
# id: the measured rows' sizes and value spread, 1,000-run table sizes).
big=$out/scaled.sqlite
rm -f "$big"
cp "$db" "$big"
copies=$(( (1000 + ${runs[2]} - 1) / ${runs[2]} - 1 ))
cols=$(sqlite3 "$big" "SELECT group_concat(name, ', ') FROM pragma_table_info('runs') WHERE name != 'id'")
scols=$(sqlite3 "$big" "SELECT group_concat(name, ', ') FROM pragma_table_info('solves') WHERE name != 'run_id'")
sqlite3 "$big" "CREATE TABLE r0 AS SELECT * FROM runs; CREATE TABLE s0 AS SELECT * FROM solves;
  WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < $copies)
  INSERT INTO runs SELECT r0.id || '-' || n.i, $cols FROM r0, n;
  WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < $copies)
  INSERT INTO solves SELECT s0.run_id || '-' || n.i, $scols FROM s0, n;
  DROP TABLE r0; DROP TABLE s0;"
start=$(date +%s.%N)
sqlite3 "$big" "$q" >/dev/null
sqlite3 "$big" "SELECT r.label, COUNT(*), AVG(s.solve_s), MAX(s.solve_s) FROM solves s JOIN runs r ON r.id = s.run_id GROUP BY r.label;" >/dev/null
end=$(date +%s.%N)
echo "scaled database: $(sqlite3 "$big" "SELECT COUNT(*) FROM runs") runs, $(sqlite3 "$big" "SELECT COUNT(*) FROM solves") solves; the same two queries in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }') s"
echo
cat "$out/cores2/summary.md"
