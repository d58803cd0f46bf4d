#!/usr/bin/env bash
# Installs exactly the Debian packages that uavrhc's build, tests and benchmarks need.
# Idempotent: checks first, and runs apt-get update only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libfcl-dev libccd-dev
  coinor-libcbc-dev
  libosmesa6-dev libgl-dev
  libassimp-dev
  catch2
  nlohmann-json3-dev libcli11-dev libfmt-dev
  libpng-dev libstb-dev fonts-dejavu-core
  glpk-utils
  libjs-three chromium
  clang-14 libclang-rt-14-dev libfuzzer-14-dev clang-format-14
  libsqlite3-dev sqlite3 snakemake slurm-wlm munge libompl-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
