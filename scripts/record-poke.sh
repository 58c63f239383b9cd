#!/usr/bin/env bash
# Records the regression poke in tests/data: hapfemd on configs/default.toml (the default beam)
# records from its first tick while hapfem-poke pushes the probe into the free end and out
# again; then the daemon stops and the recording is replayed to write its forces as CSV.
# Usage: scripts/record-poke.sh [build dir, default build/release]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/release}
out=tests/data
work=$(mktemp -d)
daemon=
trap '[ -n "$daemon" ] && kill "$daemon" 2>/dev/null; rm -rf "$work"' EXIT

# The default config with recording from the start and any free ports.
cp configs/default.toml "$work/default.toml"
cat >> "$work/default.toml" <<TOML

[recording]
directory = "."
record_at_start = "poke_beam.hfrec"
TOML
sed -i 's/^http_port = .*/http_port = 0/' "$work/default.toml"

"$build/server/hapfemd" --config "$work/default.toml" --port 0 2> "$work/log" &
daemon=$!
for _ in $(seq 100); do
  port=$(sed -n 's/.*listening on udp 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$work/log")
  [ -n "$port" ] && break
  sleep 0.1
done
[ -n "$port" ] || { cat "$work/log"; kill "$daemon"; exit 1; }
"$build/tests/server/hapfem-poke" "$port"
kill -TERM "$daemon"
wait "$daemon"
daemon=
mkdir -p "$out"
cp "$work/poke_beam.hfrec" "$out/poke_beam.hfrec"
"$build/server/hapfemd" --replay "$out/poke_beam.hfrec" --replay-forces "$out/poke_beam_forces.csv"
