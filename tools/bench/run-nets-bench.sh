#!/usr/bin/env bash
# Builds the nets benchmarks (GEMM vs OpenBLAS/Eigen, our networks, and alvinn vs libtorch
# when libtorch-dev is installed) into their own build directory and runs them, once per
# kernel backend listed in $ALVINN_BENCH_ISAS (e.g. "avx512 avx2 eigen": each run forced with
# ALVINN_ISA; default: the backend this machine picks). Each binary prints its backend.
# Usage: tools/bench/run-nets-bench.sh [extra Google Benchmark flags, e.g. --benchmark_filter=/t1]
# Build directory: $ALVINN_BENCH_BUILD_DIR, default build-bench/ in the repository.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${ALVINN_BENCH_BUILD_DIR:-$root/build-bench}"
torch=OFF
if [ -f /usr/lib/x86_64-linux-gnu/cmake/Torch/TorchConfig.cmake ]; then torch=ON; fi
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DALVINN_TESTS=OFF \
  -DALVINN_BENCH=ON -DALVINN_BENCH_TORCH="$torch" >/dev/null
targets=(alvinn_gemm_bench alvinn_nets_bench)
if [ "$torch" = ON ]; then targets+=(alvinn_torch_bench); fi
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"

echo "machine: $(lscpu | sed -n 's/^Model name: *//p') (family $(lscpu | sed -n 's/^CPU family: *//p')," \
  "model $(lscpu | sed -n 's/^Model: *//p')), $(nproc) cores; $(date -u '+%Y-%m-%d %H:%M UTC');" \
  "$(c++ --version | head -1)"
# Repetitions interleaved at random and best-of in the tables: other load on the machine
# only ever slows a run down.
flags=(--benchmark_repetitions=3 --benchmark_enable_random_interleaving=true "$@")
# OpenBLAS picks its own kernel only without these (they force the AVX2 Haswell kernel).
for isa in ${ALVINN_BENCH_ISAS:-default}; do
  isa_env=()
  if [ "$isa" != default ]; then isa_env=(ALVINN_ISA="$isa"); fi
  echo "== kernels: $isa"
  env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "${isa_env[@]}" \
    "$build/tools/bench/alvinn_gemm_bench" "${flags[@]}"
  env "${isa_env[@]}" "$build/tools/bench/alvinn_nets_bench" "${flags[@]}"
  if [ "$torch" = ON ]; then env "${isa_env[@]}" "$build/tools/bench/alvinn_torch_bench" "${flags[@]}"; fi
done
