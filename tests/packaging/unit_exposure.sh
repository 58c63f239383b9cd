#!/usr/bin/env bash
# The installed systemd units are hardened: `systemd-analyze security` rates each at most
# MAX_EXPOSURE (docs/OPERATIONS.md "Install as a service"). Usage: unit_exposure.sh MAX UNIT...
set -euo pipefail
max=$1
shift
for unit in "$@"; do
  systemd-analyze verify --man=no "$unit" 2>&1 | grep -v 'is not executable' || true
  # A template is rated as one of its instances.
  name=$(basename "$unit")
  rated=$unit
  if [[ $name == *@.service ]]; then
    rated=$(mktemp -d)/${name/@./@station.}
    cp "$unit" "$rated"
  fi
  level=$(systemd-analyze security --offline=yes "$rated" 2>&1 |
    sed -n 's/.*Overall exposure level for .*: \([0-9.]*\).*/\1/p')
  [ -n "$level" ] || { echo "unit_exposure: $name: systemd-analyze gave no exposure level"; exit 1; }
  echo "unit_exposure: $name: exposure $level (at most $max)"
  awk -v l="$level" -v m="$max" 'BEGIN { exit !(l <= m) }' || exit 1
done
