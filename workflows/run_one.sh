#!/usr/bin/env bash
# One sweep run: run_one.sh TIMEOUT_S OUTCOME_JSON PROGRAM ARGS...
# Runs the program under `timeout`, its output in log.txt beside OUTCOME_JSON, then writes
# OUTCOME_JSON (atomically) with the exit status and what it means; exits 0 so that Snakemake
# records the run as done whatever its outcome (not retried forever).
set -u
timeout_s=$1
outcome=$2
shift 2
dir=$(dirname "$outcome")
mkdir -p "$dir"
# Stopped from outside (sweep run stopped, snakemake killed, scancel): the run is stopped too
# (`timeout` runs it in a process group of its own, which a signal to this one misses, and a
# trap waits for a foreground command: hence `&` and `wait`), and no outcome is written, so a
# restart runs it again.
child=
stop() {
  if [ -n "$child" ]; then
    kill -TERM "$child" 2>/dev/null
    wait "$child"
  fi
  exit 143
}
trap stop TERM INT HUP
start=$(date +%s.%N)
timeout --kill-after=10 "$timeout_s" "$@" >"$dir/log.txt" 2>&1 &
child=$!
wait "$child"
rc=$?
end=$(date +%s.%N)
case $rc in
  0) status=ok ;;
  1) status=failed ;;       # completed: not reached, collision, or the solver gave up
  2) status=bad_input ;;
  124 | 137) status=timeout ;;
  *) status=crashed ;;
esac
wall=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')
tmp="$outcome.tmp$$"
printf '{"status": "%s", "exit_status": %d, "wall_s": %s, "timeout_s": %s, "host": "%s"}\n' \
  "$status" "$rc" "$wall" "$timeout_s" "$(hostname)" >"$tmp"
mv "$tmp" "$outcome"
