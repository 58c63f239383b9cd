#!/usr/bin/env bash
# The 1 kHz loop's figures under a haptic client: runs hapfemd on configs/default.toml (the
# default beam), pokes it twice with hapfem-poke (one pose per millisecond, 2.3 s each; each
# prints its pose -> force latency), then
# reads /metrics and prints the step time and tick period error (p50, p99, p99.9, max), the
# ticks run, missed and late, and compares them with the targets. Not part of ctest.
# Usage: bench/loop/loop_figures.sh [build dir, default build/release] [SCHED_FIFO priority, 0: off]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build/release}
fifo=${2:-0}
work=$(mktemp -d)
source scripts/lib/daemon.sh
trap 'StopDaemon; rm -rf "$work"' EXIT

sed -e 's/^http_port = .*/http_port = 0/' -e 's/^log_interval_s = .*/log_interval_s = 1.0/' \
  -e "s/^fifo_priority = .*/fifo_priority = $fifo/" configs/default.toml > "$work/default.toml"
StartDaemon "$build" "$work/default.toml" "$work/log"
sleep 1
"$build/tests/server/hapfem-poke" "$UDP_PORT"
"$build/tests/server/hapfem-poke" "$UDP_PORT"

# GET /metrics over bash's /dev/tcp (loopback only).
exec 3<>"/dev/tcp/127.0.0.1/$HTTP_PORT"
printf 'GET /metrics HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n' >&3
metrics=$(cat <&3)
exec 3>&-
StopDaemon

value() { awk -v k="$1" '$1 == k { print $2 }' <<< "$metrics"; }
us() { awk -v s="$1" 'BEGIN { printf "%.0f", s * 1e6 }'; }
run=$(value hapfem_ticks_run_total); missed=$(value hapfem_ticks_missed_total)
late=$(value hapfem_ticks_late_total)
step99=$(value 'hapfem_tick_step_quantile_seconds{quantile="0.99"}')
echo "hapfemd loop, configs/default.toml ($(grep -o '[0-9]* tets' "$work/log" | head -1)), one haptic client at 1 kHz"
grep 'realtime:' "$work/log" | sed 's/^[^ ]* //' || echo "realtime: SCHED_OTHER"
printf 'step time:          p50 %s us  p99 %s us  p99.9 %s us  max %s us\n' \
  "$(us "$(value 'hapfem_tick_step_quantile_seconds{quantile="0.5"}')")" "$(us "$step99")" \
  "$(us "$(value 'hapfem_tick_step_quantile_seconds{quantile="0.999"}')")" "$(us "$(value hapfem_tick_step_max_seconds)")"
printf 'tick period error:  p50 %s us  p99 %s us  p99.9 %s us  max %s us\n' \
  "$(us "$(value 'hapfem_tick_period_error_quantile_seconds{quantile="0.5"}')")" \
  "$(us "$(value 'hapfem_tick_period_error_quantile_seconds{quantile="0.99"}')")" \
  "$(us "$(value 'hapfem_tick_period_error_quantile_seconds{quantile="0.999"}')")" \
  "$(us "$(value hapfem_tick_period_error_max_seconds)")"
echo "ticks: $run run, $missed missed, $late late (> 250 us after the deadline)"
echo "datagrams: $(value hapfem_datagrams_received_total) received, $(value hapfem_datagrams_sent_total) sent, $(value hapfem_send_failures_total) refused by the socket"
awk -v s="$step99" -v r="$run" -v m="$missed" 'BEGIN {
  printf "target step p99 <= 900 us: %s (%.0f us)\n", (s <= 0.0009 ? "met" : "NOT met"), s * 1e6
  printf "target missed ticks <= 0.1%%: %s (%.3f%%)\n", (m <= 0.001 * (r + m) ? "met" : "NOT met"), 100 * m / (r + m)
}'
