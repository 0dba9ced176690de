#!/usr/bin/env bash
# ./test.sh: install what is missing, build Release into build/ and run the whole ctest suite; then
# build with AddressSanitizer + UBSan into build-asan/ and run every label but `gui` and `package`
# again (the install and the Debian package are tested once, from the Release build), the GL
# parity matrix for two context modes.
# -Werror is on when CI=true. Prints the wall time of each phase.
set -euo pipefail
cd "$(dirname "$0")"
jobs=$(nproc)
phase_start=$SECONDS
phase() { echo "== $1: $((SECONDS - phase_start)) s"; phase_start=$SECONDS; }

scripts/setup.sh build Release
phase "set-up and Release build"
(cd build && ctest --output-on-failure --parallel "$jobs" --timeout 600)
phase "tests (Release)"

# -O1 -g1: sanitizer reports keep line numbers while the build stays fast on 2 cores; assertions stay on.
scripts/setup.sh build-asan Debug -DFOCAL_SANITIZE=ON -DFOCAL_BUILD_BENCH=OFF -DFOCAL_BUILD_GUI=OFF \
    "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" "-DCMAKE_C_FLAGS_DEBUG=-O1 -g1"
phase "ASan + UBSan build"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$PWD/scripts/lsan-mesa.supp:print_suppressions=0
# The GL parity matrix runs for boundary and off here: the host code it checks is the same for
# every mode, the shader runs in Mesa (not instrumented), and the other modes cost ~65 s.
(cd build-asan && ctest --output-on-failure --parallel "$jobs" --timeout 900 -LE 'gui|package' \
    -E 'GlParityMatrix.*Mode/(iso|dvr|dmip)')
phase "tests (ASan + UBSan, all labels but gui and package)"
