#!/usr/bin/env bash
# The Python client rebuilds the organ's visual surface (docs/PROTOCOL.md section 6) from the
# frames of hapfemd on configs/organ.toml (127.0.0.1): python_visual_test.py. Debian's
# /usr/bin/python3, the package from the source tree.
# Usage: python_visual.sh SOURCE_DIR HAPFEMD WORK_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
source=$1 hapfemd=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cp -r "$source/configs/organ" "$work/organ"  # the scene's files, beside the config
{ printf '[metrics]\nhttp_port = 0\n'; cat "$source/configs/organ.toml"; } >"$work/organ_daemon.toml"
start_daemon "$hapfemd" "$work/organ_daemon.toml" "$work"
export PYTHONPATH=$source/clients/python
timeout 60 /usr/bin/python3 "$source/tests/clients/python_visual_test.py" "$daemon_port" \
  "$source/configs/organ/organ_visual.obj"
