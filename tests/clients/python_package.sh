#!/usr/bin/env bash
# The Python package as a user installs it, offline: a venv on Debian's /usr/bin/python3 with
# --system-site-packages (setuptools, wheel, flatbuffers, numpy from Debian), then
# `pip install --no-index --no-build-isolation` of a copy of clients/python (pip builds in the
# folder it is given). Against hapfemd on 127.0.0.1 (free ports): the example, run by the
# venv's python from outside the source tree, and python_package_test.py.
# Usage: python_package.sh SOURCE_DIR HAPFEMD WORK_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
source=$1 hapfemd=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cp -r "$source/clients/python" "$work/package"
rm -rf "$work/package/build" "$work/package"/*.egg-info
/usr/bin/python3 -m venv --system-site-packages "$work/venv"
"$work/venv/bin/python" -m pip install --no-index --no-build-isolation --quiet "$work/package"
"$work/venv/bin/python" -m pip show hapfem-client | sed 's/^/python_package: /'

start_daemon "$hapfemd" "$source/configs/default.toml" "$work"

cd "$work"  # not the source tree: the installed package is what gets imported
timeout 60 "$work/venv/bin/python" "$source/clients/python/example.py" --port "$daemon_port"
timeout 60 "$work/venv/bin/python" "$source/tests/clients/python_package_test.py" "$daemon_port" "$work/venv"
