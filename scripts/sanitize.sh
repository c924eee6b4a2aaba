#!/bin/sh
# AddressSanitizer + UndefinedBehaviorSanitizer over tidepile (issue 29): builds every library,
# stage and test with -fsanitize=address,undefined in build-asan/ and runs the test suite there.
# A sanitizer report fails the test it happens in (halt_on_error; UBSan does not recover).
# usage: scripts/sanitize.sh [ctest arguments]    e.g. scripts/sanitize.sh -L unit
#        with no arguments: the whole suite
set -eu
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTIDEPILE_SANITIZE=ON -DTIDEPILE_BUILD_BENCHMARKS=OFF \
  >/dev/null
cmake --build build-asan -j"$(nproc)"
# allocator_may_return_null=1: a request too big for memory is std::bad_alloc, as without ASan (a
# test asks for 1e12 grains and expects exit 2 with the reason).
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:allocator_may_return_null=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
ctest --test-dir build-asan --output-on-failure --no-tests=error -j"$(nproc)" "$@"
