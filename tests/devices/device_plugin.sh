#!/usr/bin/env bash
# A vendor device plugin, unchanged, on its fake SDK (fake_dhd.cc, fake_hd.cc) against the real
# hapfemd on 127.0.0.1: it presses the beam and feels a force, also through a device config that
# doubles its workspace and moves it back onto the beam; held clutched, it moves nothing and
# feels nothing; an unplugged device ends the run with the SDK's reason (exit 3, the force
# commanded to zero); without the SDK's library, and without a device, one clear line each
# (exit 2).
# Usage: device_plugin.sh dhd|openhaptics SOURCE_DIR HAPFEMD HAPFEM_DEVICE FAKE_SDK_DIR WORK_DIR
set -euo pipefail
. "$(dirname "$0")/../daemon.sh"
plugin=$1 source=$2 hapfemd=$3 device=$4 fake=$5 work=$6
case $plugin in
  dhd)  # the fake's environment prefix, and what each run must say
    env=HAPFEM_FAKE_DHD name="omega.3 (DHD)" lost="device disconnected"
    missing="libdhd.so not found" absent="dhdOpen: no device found" ;;
  openhaptics)
    env=HAPFEM_FAKE_HD name="default device (OpenHaptics)" lost="the device was unplugged"
    missing="libHD.so not found" absent="hdInitDevice: device fault" ;;
  *) echo "device_plugin: no such plugin test: $plugin" >&2; exit 2 ;;
esac
rm -rf "$work" && mkdir -p "$work"
start_daemon "$hapfemd" "$source/configs/default.toml" "$work"
expect() {  # expect STATUS TEXT COMMAND...: the exit status and a line of the output
  local status=$1 text=$2 got=0
  shift 2
  "$@" >"$work/out.txt" 2>&1 || got=$?
  cat "$work/out.txt"
  [ "$got" -eq "$status" ] || { echo "device_plugin: exit $got, expected $status: $*" >&2; exit 1; }
  grep -qF "$text" "$work/out.txt" || { echo "device_plugin: no '$text' in the output" >&2; exit 1; }
  echo "device_plugin: $plugin: ok (exit $got, '$text')"
}
run="timeout 60 $device --port $daemon_port --device $plugin --no-reconnect"
expect 0 "$name" env LD_LIBRARY_PATH="$fake" $run --duration 3 --expect-force 0.3
# The fake's poke (8 cm down to 5 cm above x = 0.1 m) at scale 2 is twice as long, around the
# same world point: x_world = (-0.1, 0, -0.08) + 2 x_device.
printf '[mapping]\nscale = 2.0\noffset_m = [-0.1, 0.0, -0.08]\n' >"$work/scaled.toml"
expect 0 "$name" env LD_LIBRARY_PATH="$fake" $run --duration 3 --expect-force 0.3 \
  --device-config "$work/scaled.toml"
# Button 1 clutches and is held the whole run: the probe stays where it began, above the beam.
printf '[buttons]\nclutch = 1\n' >"$work/clutched.toml"
expect 1 "force: largest 0.000 N" env LD_LIBRARY_PATH="$fake" "${env}_BUTTONS=2" $run \
  --duration 2 --expect-force 0.3 --device-config "$work/clutched.toml"
# Button 0 grasps and is held the whole run: the poke takes hold of the beam as it comes within
# the contact margin and lifts it on the way up.
printf '[buttons]\ngrasp = 0\n' >"$work/grasping.toml"
expect 0 "models held the surface" env LD_LIBRARY_PATH="$fake" "${env}_BUTTONS=1" $run \
  --duration 3 --expect-force 0.3 --device-config "$work/grasping.toml"
grep -q "grasp (button 0): [1-9][0-9]* models held" "$work/out.txt" ||
  { echo "device_plugin: no model held the surface" >&2; exit 1; }
expect 3 "$lost" env LD_LIBRARY_PATH="$fake" "${env}_LOST_AFTER=1500" $run --duration 3
expect 2 "$missing" $run --duration 1
expect 2 "$absent" env LD_LIBRARY_PATH="$fake" "${env}_NO_DEVICE=1" $run --duration 1
