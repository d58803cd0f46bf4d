# uavrhc sweeps on Snakemake 7.21 (README, "Sweeps"): one job per run of DIR/runs.json.
#   uavrhc sweep plan SPEC --out DIR
#   snakemake -s workflows/sweep.smk --directory DIR --cores 2
#   uavrhc sweep collect DIR
# (`uavrhc sweep run DIR --cores N [--slurm]` runs the last two.) Each job is an ordinary
# `uavrhc run ... --out DIR/runs/<id>` (or `uavrhc-ompl`); its target is DIR/runs/<id>/
# outcome.json, written by run_one.sh whatever the run's exit status (timed out, failed, bad
# input included), so a finished run is never retried and a restarted sweep runs only the
# runs without an outcome.
#
# The sweep folder is the working directory (`sweep run` starts Snakemake in it; by hand,
# --directory): every pattern below is relative to it, so the folder's name never enters a
# wildcard pattern, the --config parser (YAML) or a shell command unquoted. The shell
# commands quote every path (`:q`, shlex.quote).
import json
import os
import shlex

OUT = os.getcwd()
PLAN = json.load(open("runs.json"))
RUNS = {r["id"]: r for r in PLAN["runs"]}
ORDER = [r["id"] for r in PLAN["runs"]]
TIMEOUT = PLAN["run_timeout_s"]
RUN_ONE = os.path.join(workflow.basedir, "run_one.sh")

localrules: all

wildcard_constraints:
    id="[0-9a-f]{16}"


def command(wildcards):
    r = RUNS[wildcards.id]
    argv = [r["program"]] + r["args"] + ["--out", os.path.join(OUT, "runs", wildcards.id)]
    return " ".join(shlex.quote(a) for a in argv)


rule all:
    input:
        expand("runs/{id}/outcome.json", id=ORDER),


rule run:
    output:
        "runs/{id}/outcome.json",
    params:
        cmd=command,
        timeout=TIMEOUT,
        run_one=RUN_ONE,
    threads: 1
    resources:
        runtime=int(TIMEOUT / 60) + 2,
    shell:
        "bash {params.run_one:q} {params.timeout} {output:q} {params.cmd}"
