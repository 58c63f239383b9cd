# Sourced by the tests' shell scripts: starts the real hapfemd on a daemon config (127.0.0.1,
# on free UDP and metrics ports), stops it when the script exits.
#   start_daemon HAPFEMD CONFIG WORK_DIR   sets daemon_port (UDP) and daemon_http_port
start_daemon() {
  local hapfemd=$1 config=$2 work=$3 log
  log=$work/hapfemd.log
  sed -e 's/^http_port = .*/http_port = 0/' "$config" >"$work/hapfemd.toml"
  "$hapfemd" --config "$work/hapfemd.toml" --port 0 >"$log" 2>&1 &
  daemon_pid=$!
  trap 'kill "$daemon_pid" 2>/dev/null; wait "$daemon_pid" 2>/dev/null || true' EXIT
  daemon_port="" daemon_http_port=""
  for _ in $(seq 300); do  # up to 30 s
    daemon_port=$(sed -n 's/.*listening on udp 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$log")
    daemon_http_port=$(sed -n 's/.*metrics http 127\.0\.0\.1:\([0-9]*\).*/\1/p' "$log")
    [ -n "$daemon_port" ] && break
    kill -0 "$daemon_pid" 2>/dev/null || break
    sleep 0.1
  done
  if [ -z "$daemon_port" ]; then
    echo "start_daemon: $hapfemd did not start:" >&2
    cat "$log" >&2
    exit 1
  fi
}
