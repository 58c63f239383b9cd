#!/usr/bin/env bash
# Builds the fuzz preset (clang, ASan + UBSan, coverage) and runs each libFuzzer target for a
# bounded time from the committed corpus, and prints executions, new inputs and crashes per
# target. A crash fails the run; its input is left in build/fuzz-runs/<target>/ (add it to
# tests/fuzz/corpus/<target>/ with the fix, where ctest replays it from then on).
# Usage: scripts/fuzz.sh [seconds per target, default 60]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
build=build/fuzz
scripts/install-deps.sh
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
printf '| target | seconds | executions | executions/s | corpus (new) | crashes |\n|---|---|---|---|---|---|\n'
for target in decode session config; do
  binary="$build/tests/fuzz/hapfem_fuzz_$target"
  work="build/fuzz-runs/$target"
  rm -rf "$work" && mkdir -p "$work/corpus"
  # The seed folders, as ctest's replay has them (tests/fuzz/CMakeLists.txt writes the list).
  read -r -a seeds < "$build/tests/fuzz/hapfem_fuzz_$target.seeds"
  # libFuzzer reads folders as corpus arguments and single files through -seed_inputs.
  folders=() files=()
  for seed in "${seeds[@]}"; do
    if [ -d "$seed" ]; then folders+=("$seed"); else files+=("$seed"); fi
  done
  seed_inputs=()
  if [ "${#files[@]}" -gt 0 ]; then seed_inputs=("-seed_inputs=$(IFS=,; echo "${files[*]}")"); fi
  # The first folder takes what the run finds; the seeds are only read.
  set +e
  "$binary" -max_total_time="$seconds" -print_final_stats=1 -seed=20261215 -rss_limit_mb=2048 \
    -artifact_prefix="$work/" "${seed_inputs[@]}" "$work/corpus" "${folders[@]}" \
    > "$work/log.txt" 2>&1
  rc=$?
  set -e
  executions=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log.txt" | grep -o '[0-9]*$' || echo 0)
  found=$(find "$work/corpus" -type f | wc -l)
  crashes=$(find "$work" -maxdepth 1 -name 'crash-*' -o -maxdepth 1 -name 'leak-*' -o -maxdepth 1 -name 'timeout-*' -o -maxdepth 1 -name 'oom-*' | wc -l)
  printf '| %s | %s | %s | %s | %s | %s |\n' "$target" "$seconds" "$executions" \
    "$(( executions / seconds ))" "$found" "$crashes"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    status=1
    echo "fuzz: $target failed (exit $rc); the last lines of $work/log.txt:" >&2
    tail -30 "$work/log.txt" >&2
  fi
done
exit $status
