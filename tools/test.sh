#!/usr/bin/env bash
# The whole test suite: set up, build Release and run every test (ctest, MPI tests included);
# rebuild every module's tests under AddressSanitizer + UBSan and run them; run the threaded
# ones under ThreadSanitizer;
# build the libFuzzer targets (clang) and run each for a bounded time over the malformed corpus.
# Usage: tools/test.sh [--quick | --fuzz]
#   --quick: the Release tests only
#   --fuzz:  the fuzzing stage only (FUZZ_SECONDS per target, FUZZ_SEED, FUZZ_TARGETS="a_fuzz b_fuzz")
set -euo pipefail
cd "$(dirname "$0")/.."
stage=${1:-all}
case "$stage" in
  all | --quick | --fuzz) ;;
  *) echo "usage: tools/test.sh [--quick | --fuzz]"; exit 2 ;;
esac

if [ "$stage" != --fuzz ]; then
tools/setup.sh release
ctest --preset release

[ "$stage" = --quick ] && exit 0

# Sanitizers: every module's tests (readers, the malformed-file corpus, the CLI on every corpus
# file, the scene and camera-file parsers, the image codecs, the geometry kernels, the field,
# orientation, parallel, distributed and render code), rebuilt with ASan + UBSan. Left to the
# Release run: the CLI tests that start vrf under mpirun (Open MPI's runtime is reported as
# leaking by LeakSanitizer; the same loading, exchange and compositing code runs under the
# sanitizers in process: domain_loading_test, cell_exchange_test, binary_swap_test, ...), and the
# two that run vrf under an address-space limit (hostile_input_test, info_claims_test: ASan
# reserves terabytes of shadow address space, so no sanitized process starts under RLIMIT_AS;
# the corpus CLI test, cli_test, runs every hostile file through the sanitized vrf instead).
# The Python module and its pytest suite (ctest python_module) run in the Release stage only: an
# instrumented module cannot load into the uninstrumented python3, so VRF_PYTHON is off here.
cmake --preset asan >/dev/null
asan_tests=()
for f in tests/*/*_test.cpp; do
  case "$(basename "$f" .cpp)" in
    distributed_render_test | hybrid_determinism_test | hostile_input_test | info_claims_test) continue ;;
  esac
  asan_tests+=("$(basename "$f" .cpp)")
done
[ ${#asan_tests[@]} -ge 60 ] || { echo "asan: only ${#asan_tests[@]} test programs found"; exit 1; }
cmake --build --preset asan -j "$(nproc)" --target vrf "${asan_tests[@]}"
for t in "${asan_tests[@]}"; do
  echo "asan: $t"
  # The mpirun cases of programs that mostly run in one process stay in the Release stage too.
  filter='*'
  [ "$t" = cell_data_render_test ] && filter='-*TwoRanks*'
  [ "$t" = stored_steps_render_test ] && filter='-*TwoRanks*'
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build/asan/tests/$t" --gtest_brief=1 --gtest_filter="$filter"
done
echo "asan: ${#asan_tests[@]} test programs passed"

# ThreadSanitizer: the tests whose work runs on several threads (TBB loops, Embree's build, the
# in-process MPI ranks of the local communicator). Debian's libtbb and libembree3 are not
# instrumented: vrf states the ordering of its hand-overs to them (core/fork_join_ordering.h) and
# tools/tsan.supp suppresses the libraries' own. First a deliberate race between two loop bodies
# must be reported, or the stage proves nothing.
cmake --preset tsan >/dev/null
tsan_tests=(thread_determinism_test local_communicator_test binary_swap_test cell_exchange_test
            domain_loading_test gradient_test face_topology_test vtu_reader_test)
cmake --build --preset tsan -j "$(nproc)" --target tsan_race_canary "${tsan_tests[@]}"
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tools/tsan.supp"
if build/tsan/tests/tsan_race_canary > build/tsan/race_canary.log 2>&1 ||
   ! grep -q "WARNING: ThreadSanitizer: data race" build/tsan/race_canary.log; then
  cat build/tsan/race_canary.log
  echo "tsan: the deliberate race of tests/tsan/race_canary.cpp was not reported"
  exit 1
fi
for t in "${tsan_tests[@]}"; do
  echo "tsan: $t"
  # The reader's threaded cases: the parallel decoding (the rest of its cases run one thread).
  filter='*'
  [ "$t" = vtu_reader_test ] && filter='*Parallel*'
  "build/tsan/tests/$t" --gtest_brief=1 --gtest_filter="$filter"
done
unset TSAN_OPTIONS
echo "tsan: the canary's race reported; ${#tsan_tests[@]} test programs race-free"
fi

# Fuzzing: each target runs for FUZZ_SECONDS over a copy of its seeds. A copy that fails stops
# the run (a silent `|| true` once fuzzed an empty corpus), and every target must execute at
# least FUZZ_MIN_EXECUTIONS inputs: a target that starts and ends at once has tested nothing.
# The mutation sequence starts from a fixed FUZZ_SEED, so that a gate run walks a prefix of the
# path a longer run with the same seed has already walked (a finding is then reproducible from
# the seed, and CI is not a lottery); exploration with other seeds is `--fuzz` with FUZZ_SEED set.
cmake --preset fuzz >/dev/null
fuzz_targets=()
if [ -n "${FUZZ_TARGETS:-}" ]; then
  read -r -a fuzz_targets <<< "$FUZZ_TARGETS"
else
  for f in tests/fuzz/*_fuzz.cpp; do fuzz_targets+=("$(basename "$f" .cpp)"); done
fi
cmake --build --preset fuzz -j "$(nproc)" --target "${fuzz_targets[@]}"
seconds=${FUZZ_SECONDS:-20}
fuzz_seed=${FUZZ_SEED:-1}
min_executions=${FUZZ_MIN_EXECUTIONS:-1000}
seeds=$(mktemp -d)
trap 'rm -rf "$seeds"' EXIT
# Image seeds: the reference EXRs, and one smallest PNG, TIFF and PPM written here.
python3 tools/write_image_seeds.py "$seeds"
for target in "${fuzz_targets[@]}"; do
  work=$(mktemp -d)
  case "$target" in
    vtu_fuzz | vtk_legacy_fuzz | pvtu_fuzz)
      # Files only: tests/corpus/vtu_pieces/ is a folder of pieces, copied file by file.
      find tests/corpus tests/data -type f \( -name '*.vtk' -o -name '*.vtu' -o -name '*.pvtu' \) \
        -exec cp {} "$work"/ \;
      # Valid BINARY hexahedra in both CELLS layouts (the legacy reader's fast paths); not in
      # tests/corpus, whose files must all fail.
      if [ "$target" = vtk_legacy_fuzz ]; then cp tests/fuzz/seeds/vtk_legacy/* "$work"/; fi ;;
    vtk_xml_structured_fuzz)
      find tests/corpus tests/data -type f \( -name '*.vts' -o -name '*.vtr' -o -name '*.vti' \) -exec cp {} "$work"/ \; ;;
    exr_fuzz) cp tests/data/regression/*.exr "$work"/ ;;
    ensight_fuzz) cp tests/fuzz/seeds/ensight/* "$work"/ ;;
    scene_fuzz) cp scenes/*.json tests/data/regression/*.json tests/fuzz/seeds/scene/* "$work"/ ;;
    camera_file_fuzz) cp tests/fuzz/seeds/camera_file/*.session tests/fuzz/seeds/camera_file/*.pvcc \
                         tests/fuzz/seeds/camera_file/*.json "$work"/ ;;
    time_series_fuzz) find tests/data tests/fuzz/seeds/time_series -type f \( -name '*.pvd' -o -name '*.series' -o -name '*.vtm' \) \
                        -exec cp {} "$work"/ \; ;;
    png_fuzz) cp "$seeds"/*.png "$work"/ ;;
    tiff_fuzz) cp "$seeds"/*.tif "$work"/ ;;
    ppm_fuzz) cp "$seeds"/*.ppm "$work"/ ;;
    exodus_fuzz) cp tests/data/real/*.exo tests/fuzz/seeds/exodus/* "$work"/ ;;
    cgns_fuzz) cp tests/data/real/*.cgns "$work"/ ;;
    vrfcache_fuzz) cp tests/fuzz/seeds/vrfcache/*.vrfcache "$work"/ ;;
    *) echo "fuzz: $target has no seed rule in tools/test.sh"; exit 1 ;;
  esac
  if [ -z "$(ls -A "$work")" ]; then echo "fuzz: $target has no seeds"; exit 1; fi
  echo "fuzz: $target for ${seconds}s from $(ls "$work" | wc -l) seeds"
  "build/fuzz/tests/$target" -seed="$fuzz_seed" -max_total_time="$seconds" -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="build/fuzz/$target-" "$work" \
    > "build/fuzz/$target.log" 2>&1 || { tail -50 "build/fuzz/$target.log"; echo "fuzz: $target FAILED (seed $fuzz_seed)"; exit 1; }
  executions=$(sed -n 's/^stat::number_of_executed_units: *\([0-9]*\).*/\1/p' "build/fuzz/$target.log" | tail -1)
  echo "fuzz: $target executed ${executions:-0} inputs"
  # The EXR seeds are whole 64 x 64 float frames whose decode under ASan takes tens of
  # milliseconds at first (measured 178 and, on a loaded machine, 74 inputs in the first 10 s):
  # a fiftieth of the minimum is asked of that target.
  required=$min_executions
  [ "$target" = exr_fuzz ] && required=$((min_executions / 50))
  if [ "${executions:-0}" -lt "$required" ]; then
    tail -20 "build/fuzz/$target.log"
    echo "fuzz: $target executed ${executions:-0} inputs, fewer than $required"
    exit 1
  fi
  rm -rf "$work"
done
echo "fuzz: all targets ran ${seconds}s without a crash, each at least $min_executions inputs"
