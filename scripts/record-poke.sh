#!/usr/bin/env bash
# Records the regression poke in tests/data: hapfemd on configs/default.toml (the default beam)
# records from its first tick while hapfem-poke lets the beam settle, pushes the probe 20 mm into
# it near the clamp and takes it out again; then the daemon stops and the recording is replayed to write its forces as CSV.
# Usage: scripts/record-poke.sh [build dir, default build/release]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
out=tests/data
work=$(mktemp -d)
source scripts/lib/daemon.sh
trap 'StopDaemon; rm -rf "$work"' EXIT

# The default config with recording from the start and any free ports.
cp configs/default.toml "$work/default.toml"
cat >> "$work/default.toml" <<TOML

[recording]
directory = "recordings"
record_at_start = "poke_beam.hfrec"
TOML
sed -i 's/^http_port = .*/http_port = 0/' "$work/default.toml"
mkdir "$work/recordings"

StartDaemon "$build" "$work/default.toml" "$work/log"
"$build/tests/server/hapfem-poke" "$UDP_PORT"
StopDaemon
mkdir -p "$out"
cp "$work/recordings/poke_beam.hfrec" "$out/poke_beam.hfrec"
"$build/server/hapfemd" --replay "$out/poke_beam.hfrec" --replay-forces "$out/poke_beam_forces.csv"
