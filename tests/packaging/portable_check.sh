#!/usr/bin/env bash
# The libraries other programs load or link (libhapfem_client.so, the exported static client and
# protocol libraries) run on any x86-64: no instruction beyond the baseline. Fails on a VEX or
# EVEX encoded instruction (AVX, AVX2, FMA, AVX-512: a v-prefixed mnemonic or a ymm/zmm
# register) and on BMI1/BMI2, MOVBE and F16C ones, naming the first few.
# Usage: portable_check.sh LIBRARY...
set -euo pipefail
beyond_baseline='	(v[a-z0-9]+|andn|bextr|blsi|blsmsk|blsr|bzhi|mulx|pdep|pext|rorx|sarx|shlx|shrx|movbe)[[:space:]]|%[yz]mm[0-9]'
status=0
for library in "$@"; do
  disassembly=$(objdump -d --no-show-raw-insn "$library")
  instructions=$(grep -cE '^ +[0-9a-f]+:' <<<"$disassembly" || true)
  found=$(grep -E "$beyond_baseline" <<<"$disassembly" || true)
  if [ -n "$found" ]; then
    echo "portable_check: $library: $(wc -l <<<"$found") instructions beyond baseline x86-64 of $instructions, e.g.:"
    head -5 <<<"$found"
    status=1
  else
    echo "portable_check: $library: $instructions instructions, all baseline x86-64"
  fi
done
exit $status
