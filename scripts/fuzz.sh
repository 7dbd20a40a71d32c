#!/usr/bin/env bash
# Builds the libFuzzer harnesses of tests/fuzz (CMake preset fuzz: clang,
# AddressSanitizer + UndefinedBehaviorSanitizer) and runs each one for
# SECONDS (default 60): first over its regression inputs, then fuzzing from
# its seeds and the corpus kept in build-fuzz/corpus/<harness>/.
#
# A crash, sanitizer report, leak, out-of-memory or timeout fails the script
# (exit 1) after every harness has run; its reproducer is copied into
# tests/fuzz/regressions/<harness>/ (commit it with the fix: the normal test
# suite replays that folder) and printed in base64, for CI logs.
#
# Usage: scripts/fuzz.sh [SECONDS] [HARNESS...]
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-60}
shift || true
# The harnesses and their seeds. A new harness is added here and in
# tests/fuzz/CMakeLists.txt.
HARNESSES=(scene study run_folder png)
declare -A SEEDS=([scene]="scenes" [study]="studies tests/fuzz/seeds/study" [run_folder]="tests/fuzz/seeds/run_folder" [png]="tests/fuzz/seeds/png")
declare -A DICTS=([scene]="tests/fuzz/scene.dict" [study]="tests/fuzz/study.dict" [run_folder]="tests/fuzz/run_folder.dict" [png]="")
[ $# -gt 0 ] && HARNESSES=("$@")

bash scripts/setup.sh
cmake --preset fuzz > /dev/null
cmake --build --preset fuzz

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
command -v llvm-symbolizer > /dev/null && export ASAN_SYMBOLIZER_PATH="$(command -v llvm-symbolizer)"

failed=()
summary=()
for h in "${HARNESSES[@]}"; do
  bin=build-fuzz/tests/fuzz/fuzz_$h
  corpus=build-fuzz/corpus/$h
  artifacts=build-fuzz/artifacts/$h
  regressions=tests/fuzz/regressions/$h
  log=build-fuzz/logs/$h.log
  mkdir -p "$corpus" "$artifacts" "$regressions" "$(dirname "$log")"
  rm -f "$artifacts"/*
  dict=()
  [ -n "${DICTS[$h]}" ] && dict=(-dict="${DICTS[$h]}")
  echo "fuzz: $h for ${seconds} s"
  set +e
  # The regression inputs first (a run of 0 new inputs executes them all),
  # then the fuzzing; new inputs go to the first folder, the corpus.
  "$bin" -runs=0 -artifact_prefix="$artifacts/" "$regressions" > "$log" 2>&1 &&
    "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$artifacts/" "${dict[@]}" "$corpus" ${SEEDS[$h]} "$regressions" >> "$log" 2>&1
  rc=$?
  set -e
  done_line=$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1 || true)
  runs=$(grep -E '^stat::number_of_executed_units:' "$log" | tail -1 | awk '{print $2}' || true)
  speed=$(grep -E '^stat::average_exec_per_sec:' "$log" | tail -1 | awk '{print $2}' || true)
  cov=$(sed -nE 's/.* cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+).*/cov \1, ft \2, corpus \3/p' <<< "$done_line")
  line="$h: ${runs:-?} executions (${speed:-?}/s), ${cov:-no final stats}"
  if [ $rc -ne 0 ]; then
    line="$line: FAILED (exit $rc), log $log"
    failed+=("$h")
    grep -E 'ERROR|SUMMARY|uavform fuzz finding|runtime error|Assertion' "$log" | head -20 || true
    for a in "$artifacts"/*; do
      [ -f "$a" ] || continue
      cp "$a" "$regressions/"
      echo "fuzz: reproducer kept as $regressions/$(basename "$a") ($(stat -c %s "$a") bytes); base64:"
      base64 -w 0 "$a" | head -c 65536
      echo
    done
  fi
  summary+=("$line")
done

echo "fuzz: summary"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]}: reproducers are in tests/fuzz/regressions/ (replayed by scripts/test.sh)"
  exit 1
fi
