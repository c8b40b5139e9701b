#!/usr/bin/env bash
# Helper of tests/fuzz/CMakeLists.txt.
#   run_fuzz.sh build SRC BIN CLANG CLANGXX   configure + build the libFuzzer tree in BIN
#   run_fuzz.sh run BIN NAME SECONDS SEEDS    run fuzz_NAME for SECONDS on a copy of SEEDS
set -euo pipefail
mode="$1"; shift
case "$mode" in
  build)
    src="$1" bin="$2" cc="$3" cxx="$4"
    launcher=()
    if command -v ccache >/dev/null; then
      launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
    fi
    # -O1 -g1 as the sanitizer tree (decisions 119, 145): about half the compile CPU of
    # RelWithDebInfo's -O2 -g, symbolised stacks all the same.
    cmake -S "$src" -B "$bin" -G "Unix Makefiles" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
      -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" -DTUBEWALK_FUZZ=ON \
      -DTUBEWALK_BUILD_TESTS=OFF -DTUBEWALK_BUILD_BENCH=OFF -DTUBEWALK_BUILD_APPS=OFF "${launcher[@]}" >/dev/null
    # TUBEWALK_FUZZ_JOBS: parallel compile jobs (default: the cores; 1 on a shared machine).
    cmake --build "$bin" -j"${TUBEWALK_FUZZ_JOBS:-$(nproc 2>/dev/null || echo 2)}" --target tubewalk_fuzz_targets
    ;;
  run)
    bin="$1" name="$2" secs="$3" seeds="$4"
    exe="$bin/bin/fuzz_$name"
    corpus="$bin/corpus/$name"
    mkdir -p "$corpus" "$bin/artifacts/$name"
    # UBSan findings abort (-fno-sanitize-recover); leaks are findings too.
    export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:${ASAN_OPTIONS:-}"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}"
    # Seeds are read, never written; new inputs go to the corpus under the build tree.
    "$exe" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$bin/artifacts/$name/" "$corpus" "$seeds" 2>&1 | tail -n 40
    rc=${PIPESTATUS[0]}
    if [ "$rc" -ne 0 ]; then
      echo "fuzz_$name found a failing input (rc $rc); see $bin/artifacts/$name/" >&2
      exit 1
    fi
    ;;
  *) echo "usage: run_fuzz.sh build|run ..." >&2; exit 2 ;;
esac
