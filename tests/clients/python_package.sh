#!/usr/bin/env bash
# The Python package as a user installs it, offline: a venv on Debian's /usr/bin/python3 with
# --system-site-packages (setuptools, wheel, flatbuffers, numpy from Debian), then
# `pip install --no-index --no-build-isolation` of a copy of clients/python (pip builds in the
# folder it is given). Against hapfemd on 127.0.0.1 (free ports): the example, run by the
# venv's python from outside the source tree, and python_package_test.py.
# Usage: python_package.sh SOURCE_DIR HAPFEMD WORK_DIR
set -euo pipefail
source=$1 hapfemd=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cp -r "$source/clients/python" "$work/package"
rm -rf "$work/package/build" "$work/package"/*.egg-info
/usr/bin/python3 -m venv --system-site-packages "$work/venv"
"$work/venv/bin/python" -m pip install --no-index --no-build-isolation --quiet "$work/package"
"$work/venv/bin/python" -m pip show hapfem-client | sed 's/^/python_package: /'

sed -e 's/^http_port = .*/http_port = 0/' "$source/configs/default.toml" >"$work/hapfemd.toml"
"$hapfemd" --config "$work/hapfemd.toml" --port 0 >"$work/hapfemd.log" 2>&1 &
daemon=$!
trap 'kill "$daemon" 2>/dev/null; wait "$daemon" 2>/dev/null || true' EXIT
port=""
for _ in $(seq 300); do
  port=$(sed -n 's/.*listening on udp 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$work/hapfemd.log")
  [ -n "$port" ] && break
  kill -0 "$daemon" 2>/dev/null || break
  sleep 0.1
done
[ -n "$port" ] || { echo "python_package: hapfemd did not start" >&2; cat "$work/hapfemd.log" >&2; exit 1; }

cd "$work"  # not the source tree: the installed package is what gets imported
timeout 60 "$work/venv/bin/python" "$source/clients/python/example.py" --port "$port"
timeout 60 "$work/venv/bin/python" "$source/tests/clients/python_package_test.py" "$port" "$work/venv"
