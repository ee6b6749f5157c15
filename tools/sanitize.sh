#!/usr/bin/env bash
# The sanitizer job (CI runs it after the Release suite): one clang tree with
# AddressSanitizer (leaks included) and UndefinedBehaviorSanitizer at -O1, asserts on,
# every report fatal, instrumented for coverage too. It runs the unit tests (the command
# line's end-to-end tests and the Python module stay in the Release job), then every
# libFuzzer program for FUZZ_SECONDS (default 30) on the repository's corpus (tools/fuzz.sh).
# Needs the packages tools/setup.sh installs (clang, libomp).
#   tools/sanitize.sh                  # into ./build-sanitize
#   SANITIZE_BUILD_DIR=dir FUZZ_SECONDS=600 tools/sanitize.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SANITIZE_BUILD_DIR:-$root/build-sanitize}"
export SANITIZE_BUILD_DIR="$build"

CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug \
  -DTWINBENCH_SANITIZE=ON -DTWINBENCH_FUZZ=ON -DTWINBENCH_CLI_TESTS=OFF -DTWINBENCH_PYTHON=OFF \
  -DTWINBENCH_WITH_MPI=OFF
cmake --build "$build" -j"$(nproc)"

# Leaks inside the libraries the bench calls are theirs: tools/sanitize.supp names each.
# intercept_tls_get_addr=0: the leak checker then does not walk the dynamic TLS blocks of
# loaded libraries (Mesa's, LLVM's), whose records clang 14's runtime misreads under
# Debian 12's glibc: the checker's own tracer died with SIGSEGV at the exit of
# Rectification.ADistortedTurnedPair... run alone, every time ("DTLS 24 at 0x2e3a-
# 0x400003f3c"), after a change elsewhere moved the binary's layout. A block held only
# through such storage would go unseen by the leak check.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:intercept_tls_get_addr=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/tools/sanitize.supp:print_suppressions=0"
# Left to the Release job: three suites that spend minutes inside PCL's SHOT / CSHOT
# descriptors (not instrumented; their FPFH siblings run the same code of ours), the default
# twin's whole model build (19 rendered views: 46 s in Release), the golden campaigns' poses
# processed again (74 s in Release) and the dual-arm torso's identification ladder (Ceres):
# each over 600 s here, their stages have their own suites (the Panda's ladder runs, 208 s).
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" \
  -E '^(Descriptors/CoarseOnHand.*/(SHOT|CSHOT)|FeatureEvaluation.ShotAndCshotOnTheHand|ModelBuild.UprightSequenceOfTheDefaultTwin|GoldenRecords.PosesProcessedNowGiveTheRecordedOnes|IdentifyLadder.DualArmTorsoWithItsCoupledPassiveJoint)'
"$root/tools/fuzz.sh" "${FUZZ_SECONDS:-30}"
