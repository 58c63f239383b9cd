# Sourced by scripts that run hapfemd in the background (scripts/record-poke.sh,
# bench/loop/loop_figures.sh). StartDaemon BUILD CONFIG LOG starts it on any free ports and sets
# DAEMON (pid), UDP_PORT and HTTP_PORT; StopDaemon sends SIGTERM and waits.

StartDaemon() {
  local build=$1 config=$2 log=$3 ports=
  "$build/server/hapfemd" --config "$config" --port 0 2> "$log" &
  DAEMON=$!
  for _ in $(seq 100); do
    ports=$(sed -n 's/.*listening on udp 127\.0\.0\.1:\([0-9]*\)\(, metrics http 127\.0\.0\.1:\([0-9]*\)\)\{0,1\}.*/\1 \3/p' "$log")
    [ -n "$ports" ] && break
    sleep 0.1
  done
  if [ -z "$ports" ]; then
    cat "$log" >&2
    return 1
  fi
  read -r UDP_PORT HTTP_PORT <<< "$ports"
}

StopDaemon() {
  [ -n "${DAEMON:-}" ] || return 0
  kill -TERM "$DAEMON"
  wait "$DAEMON" || true
  DAEMON=
}
