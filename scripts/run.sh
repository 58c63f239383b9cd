#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: installs what is missing, builds Release, and runs
# the default scene. Until the hapfemd server lands this runs the solver demo (hapfem-sim) on
# configs/beam.toml; extra arguments go to hapfem-sim (e.g. --static, --steps 5000).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
exec build/release/solver/demo/hapfem-sim configs/beam.toml "$@"
