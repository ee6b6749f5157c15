#!/usr/bin/env bash
# Runs the libFuzzer programs of the sanitizer tree (tools/sanitize.sh builds them) on a
# corpus gathered from the repository's own files: the scenarios, identify configs, URDFs,
# the golden poses.jsonl, and tests/fuzz/seeds/<target>/ (files the twin wrote) with every
# earlier crash in tests/fuzz/regressions/<target>/.
#   tools/fuzz.sh [SECONDS [TARGET...]]     # default: 60 s for each target
# A crash, leak, hang (> 10 s on one input) or undocumented exception stops with the input
# saved in <tree>/fuzz/artifacts/<target>/; copy it to tests/fuzz/regressions/<target>/ once
# fixed. Prints each target's executions.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SANITIZE_BUILD_DIR:-$root/build-sanitize}"
seconds="${1:-60}"
[ $# -gt 0 ] && shift
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(scenario identify urdf measurement_log poses_jsonl views_json dataset cloud)

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/tools/sanitize.supp}"

status=0
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz_$t"
  [ -x "$exe" ] || { echo "fuzz: $exe missing (run tools/sanitize.sh first)" >&2; exit 2; }
  corpus="$build/fuzz/corpus/$t"
  artifacts="$build/fuzz/artifacts/$t"
  mkdir -p "$corpus" "$artifacts"
  seed() { for f in "$@"; do [ -f "$f" ] && cp "$f" "$corpus/$(basename "$(dirname "$f")")_$(basename "$f")"; done; return 0; }
  case "$t" in
    scenario) seed "$root"/scenarios/*.yaml ;;
    identify) seed "$root"/scenarios/identify/*.yaml ;;
    urdf) seed "$root"/models/*.urdf "$root"/models/robots/*.urdf ;;
    poses_jsonl) seed "$root"/tests/data/golden/*/poses.jsonl ;;
  esac
  seed "$root"/tests/fuzz/seeds/"$t"/* "$root"/tests/fuzz/regressions/"$t"/*
  log="$build/fuzz/$t.log"
  if "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=4096 -max_len=65536 \
       -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" > "$log" 2>&1; then
    runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
    echo "fuzz $t: $runs executions in $seconds s, $cov, corpus $(ls "$corpus" | wc -l) files, no crash"
  else
    echo "fuzz $t: FAILED (input in $artifacts/; log $log):" >&2
    grep -E "ERROR|SUMMARY|==[0-9]+==|deadly|uncaught|terminate|#[0-9]+ 0x" "$log" | head -40 >&2
    status=1
  fi
done
exit $status
