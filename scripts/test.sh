#!/usr/bin/env bash
# Passes the tests on a fresh Debian 12 machine: installs what is missing, builds Release with
# tests (warnings are errors), and runs ctest. Usage: scripts/test.sh [release|debug|asan]
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"
scripts/install-deps.sh
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)"
ctest --preset "$preset" -j "$(nproc)"
