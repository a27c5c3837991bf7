#!/bin/bash
# Fuzzes every reader with libFuzzer (clang, ASan + UBSan): builds build-fuzz/ (PHONGSPLAT_FUZZ=ON), then
# runs each target for SECONDS from its seed corpus (tests/fuzz/corpus/<target>), two at a time, and
# prints one line per target: executions, coverage (edges), corpus size, findings. A finding's input is
# left in build-fuzz/findings/<target>/; fix the reader, then keep the input as
# tests/fuzz/corpus/<target>/crash-<what> so the regular suite replays it.
# usage: tools/fuzz.sh [SECONDS per target, default 60] [TARGET...]
#   FUZZ_SEED=N: libFuzzer's random seed (CI fixes it, so that a short run explores the same inputs each time)
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(ply xyz las mesh splat_ply camera store)
build=$repo/build-fuzz
# FUZZ_NO_BUILD=1: run the targets already built (while another build uses the tree).
if [[ ${FUZZ_NO_BUILD:-} != 1 ]]; then
bash "$repo/tools/configure-sanitized.sh" >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"
fi
# allocator_may_return_null: an allocation too big to make throws std::bad_alloc, as in a normal build,
# which the harness reports unless a reader turns it into an InputError.
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$repo/tests/sanitizer/lsan.supp:print_suppressions=0  # third-party leaks, named there
run_one() {
  local t=$1 work=$build/fuzz-work/$1
  mkdir -p "$work/corpus" "$build/findings/$t"
  cp -n "$repo/tests/fuzz/corpus/$t"/* "$work/corpus/" 2>/dev/null || true
  local status=0
  rm -f "$work/finding"
  "$build/tests/fuzz/fuzz_$t" "$work/corpus" -max_total_time="$seconds" ${FUZZ_SEED:+-seed=$FUZZ_SEED} -print_final_stats=1 -rss_limit_mb=2048 \
    -timeout=20 -artifact_prefix="$build/findings/$t/" -close_fd_mask=1 >"$work/log" 2>&1 || status=$?
  local execs cov units
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log" | grep -o '[0-9]*$' || echo 0)
  cov=$(grep -o 'cov: [0-9]*' "$work/log" | tail -1 | grep -o '[0-9]*' || echo 0)
  units=$(ls "$work/corpus" | wc -l)
  ((status == 0)) || echo "$status" >"$work/finding"
  printf '%-10s %10s executions  %6s edges  %5s corpus inputs  %s\n' "$t" "$execs" "$cov" "$units" \
    "$( ((status == 0)) && echo 'no finding' || echo "FINDING (exit $status): $(ls "$build/findings/$t" | head -3 | tr '\n' ' ')see $work/log")"
}
pids=()
for t in "${targets[@]}"; do
  run_one "$t" &
  pids+=($!)
  if ((${#pids[@]} >= $(nproc))); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait
found=0
for t in "${targets[@]}"; do [[ -e $build/fuzz-work/$t/finding ]] && found=1; done
exit $found
