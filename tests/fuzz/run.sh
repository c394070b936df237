#!/usr/bin/env bash
# The sanitized half of the suite, in three steps that ctest runs as three tests (tests/CMakeLists.txt): the
# first builds, the other two run beside each other (and beside the rest of the suite) once it has.
#   build   builds the libFuzzer targets and the `unit` and `gl` test executables with clang, AddressSanitizer
#           and UBSan in BUILD/fuzz-build (-O1 with line tables only, just these targets; unity builds and ccache as
#           CMakeLists.txt sets them)
#   fuzz    runs each target over its seeds (tests/fuzz/seeds, every input kept in tests/regressions, the small
#           shared models); FUZZ_RUNS=N adds N mutated inputs per target from a fixed seed (-seed=1; libFuzzer
#           loads the corpus sorted, so a given build mutates the same way every run): the ctest sets 10 000.
#           Any crash, sanitizer report, leak, hang (10 s on one input) or allocation past 2 GB fails, and the
#           input is kept in BUILD/fuzz-build/findings/ (add it to tests/regressions once fixed). A real
#           campaign is FUZZ_RUNS=1000000 or more, by hand.
#   tests   runs the `unit` and `gl` tests under ASan (leaks included; OSMesa's own context allocations are
#           suppressed, lsan.supp) and UBSan, but the four whose CPU brute-force checks take minutes under
#           the sanitizers (CI time; they run unsanitized in the `gl` label; the code they check runs
#           sanitized in the other tests)
#   all     the three in turn (by hand)
#   [FUZZ_RUNS=30000] tests/fuzz/run.sh MODE SOURCE_DIR BUILD_DIR MODELS_DIR
set -euo pipefail
mode=$1 src=$2 build=$3/fuzz-build models=$4 runs=${FUZZ_RUNS:-0}
if ! command -v clang++ > /dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a > /dev/null 2>&1; then
    echo "skipped: clang++ and libFuzzer (Debian's clang and libclang-rt-14-dev, which .ci/setup installs) are needed"
    exit 77
fi
fuzzers=(fuzz_mesh fuzz_atlas fuzz_options fuzz_batch fuzz_ktx2)
labels=(unit gl)
slow="March.HierarchicalFindsEveryColumnTheRayCrosses:Axes.ThinRodAndPlateSurviveEveryView"
slow+=":March.SilhouettesAtLeastAsGoodAsADenseLinearMarch:March.FramesAtTheAtlasBorderWalkTheirOwnTile"
# (The two block-map verify comparisons and the four slowest picture comparisons, left out on 2026-12-23 when
# CI took 19-22 min, run sanitized again since the unity builds and precompiled headers cut the sanitized
# build from 298 s to 105 s.) The slowest of them, the block maps' verify comparison on man-made shapes (49 s of
# the sanitized gl run's 386 s, its critical path in CI), is left out again since 2026-12-24 (eighth session),
# when CI took 19.7 min: the unit label's BlockCompression tests run the same decoders sanitized.
slow+=":BlockMaps.DrawnWithinTheirBoundsOfThePngAtlasOnManMadeShapes"
# The sparse layers' picture comparison (59 s of the sanitized gl run since its paired cases, 2026-12-25,
# fifteenth session, when CI took 18.1 and 19.2 min): the unit label's SparseDepth tests run the pages, the
# pairs and the table sanitized, and MapsStayWholeWherePagesWouldTakeMore the sparse upload.
slow+=":Preview.SparseDepthDrawsAsDense"

build() {
    local targets=("${fuzzers[@]}")
    for label in "${labels[@]}"; do targets+=("impostor_${label}_tests"); done
    local t0=$SECONDS
    cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Sanitized -DCMAKE_CXX_FLAGS_SANITIZED="-O1 -gline-tables-only" \
        -DCMAKE_CXX_COMPILER=clang++ -DIMPOSTOR_FUZZ=ON -DIMPOSTOR_BUILD_TESTS=ON \
        -DIMPOSTOR_BUILD_BENCH=ON > "$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
    cmake --build "$build" --parallel 2 --target "${targets[@]}" > "$build.build.log" 2>&1 || { tail -50 "$build.build.log"; exit 1; }
    echo "sanitized build of ${targets[*]}: $((SECONDS - t0)) s"
}

fuzz() {
    mkdir -p "$build/findings"
    local seeds=$build/seeds status=0
    rm -rf "$seeds" "$build/corpus"
    mkdir -p "$seeds/mesh" "$build/corpus"
    cp "$src"/tests/fuzz/seeds/mesh/* "$src"/tests/regressions/*.{off,ply,stl,obj,gltf,glb} "$seeds/mesh/"
    for m in Box.glb AnimatedMorphCube.glb BoxAnimated.glb SimpleSkin.gltf kenney/grass-small.glb; do
        if [ -f "$models/$m" ]; then cp "$models/$m" "$seeds/mesh/"; fi
    done
    run() {  # target seeds
        local target=$1 dir=$2
        rm -rf "$build/corpus/$target" && mkdir -p "$build/corpus/$target"
        local t0=$SECONDS
        if "$build/tests/fuzz/$target" -seed=1 -runs="$runs" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
            -artifact_prefix="$build/findings/$target-" "$build/corpus/$target" "$dir" > "$build/$target.log" 2>&1; then
            echo "$target: the seeds and $runs mutated inputs, no finding ($((SECONDS - t0)) s)"
        else
            echo "$target: FINDING after $((SECONDS - t0)) s:"; grep -E "ERROR|runtime error|SUMMARY|Test unit written" "$build/$target.log" | head -20
            status=1
        fi
    }
    run fuzz_mesh "$seeds/mesh"
    run fuzz_atlas "$src/tests/fuzz/seeds/atlas"
    run fuzz_options "$src/tests/fuzz/seeds/options"
    run fuzz_batch "$src/tests/fuzz/seeds/batch"
    run fuzz_ktx2 "$src/tests/fuzz/seeds/ktx2"
    return $status
}

tests() {
    local status=0
    for label in "${labels[@]}"; do
        local t0=$SECONDS filter="*"
        [ "$label" = gl ] && filter="-$slow"
        if ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions="$src/tests/fuzz/lsan.supp" \
            "$build/tests/impostor_${label}_tests" --gtest_filter="$filter" > "$build/$label.log" 2>&1; then
            echo "$label tests under ASan and UBSan: $(grep -E '^\[  PASSED  \]' "$build/$label.log") ($((SECONDS - t0)) s)"
        else
            echo "$label tests under ASan and UBSan: FAILED"; grep -E "ERROR|runtime error|SUMMARY|FAILED|Failure" "$build/$label.log" | head -30
            status=1
        fi
    done
    return $status
}

case "$mode" in
    build) build ;;
    fuzz) fuzz ;;
    tests) tests ;;
    all) build && fuzz && tests ;;
    *) echo "run.sh: MODE is build, fuzz, tests or all, not '$mode'"; exit 2 ;;
esac
