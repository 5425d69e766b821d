#!/usr/bin/env bash
# The whole test suite: set up, build Release and run every test (ctest, MPI tests included);
# rebuild the input-parsing, image and geometry tests under AddressSanitizer + UBSan and run them;
# build the libFuzzer targets (clang) and run each for a bounded time over the malformed corpus.
# Usage: tools/test.sh [--quick]   (--quick: the Release tests only)
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
[ "${1:-}" = "--quick" ] && quick=1

tools/setup.sh release
ctest --preset release

[ "$quick" -eq 1 ] && exit 0

# Sanitizers: the code that parses untrusted input (readers, the malformed-file corpus, the CLI on
# every corpus file), the image codecs and the geometry kernels, rebuilt with ASan + UBSan.
cmake --preset asan >/dev/null
asan_tests=()
# The distributed-render CLI test is left to the Release run: it starts vrf under mpirun, whose
# runtime LeakSanitizer reports as leaking; the same loading code (cell packing, node merging)
# runs under the sanitizers in-process through domain_partition_test.
for f in tests/io/*_test.cpp tests/mesh/*_test.cpp tests/image/*_test.cpp tests/app/*_test.cpp tests/accel/*_test.cpp \
         tests/render/domain_partition_test.cpp; do
  [ "$(basename "$f" .cpp)" = distributed_render_test ] && continue
  asan_tests+=("$(basename "$f" .cpp)")
done
cmake --build --preset asan -j "$(nproc)" --target vrf "${asan_tests[@]}"
for t in "${asan_tests[@]}"; do
  echo "asan: $t"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build/asan/tests/$t" --gtest_brief=1
done

# Fuzzing: each reader's target runs for FUZZ_SECONDS over a copy of the corpus.
cmake --preset fuzz >/dev/null
fuzz_targets=()
for f in tests/fuzz/*_fuzz.cpp; do fuzz_targets+=("$(basename "$f" .cpp)"); done
cmake --build --preset fuzz -j "$(nproc)" --target "${fuzz_targets[@]}"
seconds=${FUZZ_SECONDS:-60}
for target in "${fuzz_targets[@]}"; do
  work=$(mktemp -d)
  cp tests/corpus/* "$work"/ 2>/dev/null || true
  find tests/data -type f \( -name '*.vtk' -o -name '*.vtu' \) -exec cp {} "$work"/ \; 2>/dev/null || true
  echo "fuzz: $target for ${seconds}s"
  "build/fuzz/tests/$target" -max_total_time="$seconds" -max_len=65536 -print_final_stats=1 "$work" \
    > "build/fuzz/$target.log" 2>&1 || { tail -50 "build/fuzz/$target.log"; echo "fuzz: $target FAILED"; exit 1; }
  grep -E 'stat::number_of_executed_units' "build/fuzz/$target.log" || true
  rm -rf "$work"
done
echo "fuzz: all targets ran ${seconds}s without a crash"
