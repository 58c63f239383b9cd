#!/usr/bin/env bash
# The dhd device plugin, unchanged, on the fake libdhd.so (fake_dhd.cc) against the real
# hapfemd on 127.0.0.1: it presses the beam and feels a force; an unplugged device ends the run
# with the SDK's reason (exit 3, the force commanded to zero); without the SDK's library, and
# without a device, one clear line each (exit 2).
# Usage: dhd_plugin.sh SOURCE_DIR HAPFEMD HAPFEM_DEVICE FAKE_SDK_DIR WORK_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
source=$1 hapfemd=$2 device=$3 fake=$4 work=$5
rm -rf "$work" && mkdir -p "$work"
start_daemon "$hapfemd" "$source/configs/default.toml" "$work"
expect() {  # expect STATUS TEXT COMMAND...: the exit status and a line of the output
  local status=$1 text=$2 got=0
  shift 2
  "$@" >"$work/out.txt" 2>&1 || got=$?
  cat "$work/out.txt"
  [ "$got" -eq "$status" ] || { echo "dhd_plugin: exit $got, expected $status: $*" >&2; exit 1; }
  grep -qF "$text" "$work/out.txt" || { echo "dhd_plugin: no '$text' in the output" >&2; exit 1; }
  echo "dhd_plugin: ok (exit $got, '$text')"
}
run="timeout 60 $device --port $daemon_port --device dhd --no-reconnect"
expect 0 "omega.3 (DHD)" env LD_LIBRARY_PATH="$fake" $run --duration 3 --expect-force 0.3
expect 3 "device disconnected" \
  env LD_LIBRARY_PATH="$fake" HAPFEM_FAKE_DHD_LOST_AFTER=1500 $run --duration 3
expect 2 "libdhd.so not found" $run --duration 1
expect 2 "dhdOpen: no device found" \
  env LD_LIBRARY_PATH="$fake" HAPFEM_FAKE_DHD_NO_DEVICE=1 $run --duration 1
