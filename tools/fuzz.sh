#!/usr/bin/env bash
# The libFuzzer harnesses of tests/fuzz/ (one per reader of outside input), built with clang,
# ASan and UBSan into their own build folder, $ALVINN_FUZZ_BUILD_DIR (default build-fuzz/).
# Needs clang and libFuzzer (tools/install-deps.sh installs them).
#
#   tools/fuzz.sh build                       configure and build every harness
#   tools/fuzz.sh list                        the harnesses
#   tools/fuzz.sh HARNESS SECONDS [ARGS...]   build, then fuzz HARNESS for SECONDS
#
# A run starts from the seed corpus tests/fuzz/corpus/HARNESS/ (read, never written) and a
# work corpus in the build folder (kept between runs, so long runs build on each other);
# crash inputs go to BUILD/artifacts/HARNESS/. Each run appends "harness seconds runs status"
# (the seconds it really ran) to BUILD/fuzz-runs.tsv. ALVINN_FUZZ_FRESH=1 empties the work
# corpus first. Exit status: 0 when the harness found
# nothing. Extra ARGS go to libFuzzer (e.g. -jobs=2, -max_len=4096). Every test run replays
# the seed corpora (FuzzCorpus.*); with -DALVINN_FUZZ_TESTS=ON CTest also runs this script
# (Fuzz.Build, then each harness for 5 s). Run it niced on a shared machine.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${ALVINN_FUZZ_BUILD_DIR:-$root/build-fuzz}"
read -r -a harnesses <<<"$(sed -n 's/^set(ALVINN_FUZZ_HARNESSES \(.*\))$/\1/p' \
  "$root/tests/fuzz/harnesses.cmake")"

configure_and_build() {
  local launcher=()
  if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  if [[ ! -f "$build/CMakeCache.txt" ]]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
      -DALVINN_FUZZ=ON -DALVINN_SANITIZE=ON -DALVINN_NATIVE=OFF -DALVINN_TESTS=OFF >/dev/null
  fi
  cmake --build "$build" --target alvinn_fuzzers -j "${ALVINN_FUZZ_JOBS:-$(nproc)}"
}

case "${1:-}" in
  build)
    configure_and_build
    exit 0
    ;;
  list)
    printf '%s\n' "${harnesses[@]}"
    exit 0
    ;;
  "" | -h | --help)
    sed -n '2,17p' "$0"
    exit 2
    ;;
esac

harness="$1"
seconds="${2:?usage: tools/fuzz.sh HARNESS SECONDS [libFuzzer args]}"
shift 2
if [[ ! " ${harnesses[*]} " == *" $harness "* ]]; then
  echo "fuzz.sh: unknown harness '$harness' (tools/fuzz.sh list)" >&2
  exit 2
fi
configure_and_build >/dev/null
work="$build/corpus/$harness"
artifacts="$build/artifacts/$harness"
# ALVINN_FUZZ_FRESH=1 (the test suite's short runs) starts from the seed corpus alone, so a
# run with a fixed -seed tries the same inputs on every machine and every repetition.
if [[ "${ALVINN_FUZZ_FRESH:-0}" == 1 ]]; then rm -rf "$work"; fi
mkdir -p "$work" "$artifacts"
log="$build/logs/$harness-$(date -u +%Y%m%dT%H%M%S)-$$.log"
mkdir -p "$(dirname "$log")"
# Leaks and memory: LSan on, one input may use at most 2 GiB (allocation bombs are findings).
# A malloc() that cannot succeed returns NULL, as glibc's does: the harnesses have that built
# in (tests/fuzz/asan_options.cpp says why), and ASAN_OPTIONS overrides only the flags it names.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
start=$(date +%s)
"$build/tests/fuzz/fuzz_$harness" "$work" "$root/tests/fuzz/corpus/$harness" \
  -max_total_time="$seconds" -rss_limit_mb=2560 -malloc_limit_mb=2048 -timeout=25 \
  -print_final_stats=1 -artifact_prefix="$artifacts/" "$@" >"$log" 2>&1 || status=$?
elapsed=$(($(date +%s) - start))
runs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)"
printf '%s\t%s\t%s\t%s\n' "$harness" "$elapsed" "${runs:-0}" "$status" >>"$build/fuzz-runs.tsv"
if [[ $status -ne 0 ]]; then
  echo "fuzz.sh: $harness FOUND SOMETHING (status $status; log $log, inputs in $artifacts):" >&2
  grep -E "FINDING|ERROR: |SUMMARY|runtime error|Test unit written" "$log" | head -20 >&2 || true
  exit "$status"
fi
echo "fuzz.sh: $harness: ${runs:-0} inputs in ${elapsed} s, nothing found (log $log)"
