#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: installs what is missing, builds Release, and starts
# the daemon on the default scene (configs/default.toml: UDP 127.0.0.1:47600, metrics on
# http://127.0.0.1:47601/metrics). Stop it with Ctrl-C. Extra arguments go to hapfemd
# (e.g. --port 0, --log-level debug, --check-config; docs/OPERATIONS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
exec build/release/server/hapfemd --config configs/default.toml "$@"
