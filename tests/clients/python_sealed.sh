#!/usr/bin/env bash
# The Python client in the sealed mode (docs/PROTOCOL.md section 11) against a sealed hapfemd on
# 127.0.0.1: the example with --key-file feels a force and gets the mesh and a frame; a plain
# session and one with another key get no answer at all. Debian's /usr/bin/python3 with
# python3-nacl, the package from the source tree.
# Usage: python_sealed.sh SOURCE_DIR HAPFEMD WORK_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
source=$1 hapfemd=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
umask 077
/usr/bin/python3 -c "import os; print(os.urandom(32).hex())" >"$work/hapfemd.key"
/usr/bin/python3 -c "import os; print(os.urandom(32).hex())" >"$work/other.key"
{ cat "$source/configs/default.toml"; printf '\n[security]\nkey_file = "%s"\n' "$work/hapfemd.key"; } \
  >"$work/sealed.toml"
start_daemon "$hapfemd" "$work/sealed.toml" "$work"
export PYTHONPATH=$source/clients/python
timeout 60 /usr/bin/python3 "$source/clients/python/example.py" --port "$daemon_port" \
  --key-file "$work/hapfemd.key"
timeout 60 /usr/bin/python3 "$source/tests/clients/python_sealed_test.py" "$daemon_port" \
  "$work/other.key"
