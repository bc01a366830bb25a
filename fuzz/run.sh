#!/usr/bin/env bash
# Bounded fuzzing run (docs/FUZZING.md): builds the fuzz targets with libFuzzer on stable Rust
# (sanitizer-coverage flags in RUSTFLAGS, no cargo-fuzz, no nightly) and runs each target in
# turn, one process at a time, for FUZZ_SECONDS seconds from its seed corpus. Exits non-zero
# on any crash, panic, timeout (one input over FUZZ_TIMEOUT s) or allocation over
# FUZZ_RSS_MB MiB; the input that did it is left in fuzz/target/artifacts/TARGET/.
#
#   fuzz/run.sh                      # every target, 45 s each
#   FUZZ_SECONDS=600 fuzz/run.sh exr # one target, longer
#   FUZZ_RUNS=1000000 fuzz/run.sh    # a fixed number of executions per target instead of a time
#
# Each target's log is fuzz/target/logs/TARGET.log; new inputs that add coverage go to
# fuzz/target/corpus/TARGET (kept between runs, never committed). Prints one line per
# target and closes with "fuzz: N passed, N failed".
set -uo pipefail
cd "$(dirname "$0")"
FUZZ=$PWD
ROOT=$(cd .. && pwd)

SECONDS_EACH=${FUZZ_SECONDS:-45}
RUNS=${FUZZ_RUNS:-}
TIMEOUT=${FUZZ_TIMEOUT:-5}
RSS_MB=${FUZZ_RSS_MB:-2048}
ALL_TARGETS=(exr hdr pfm ply obj rule_json scene_toml)
if [ $# -gt 0 ]; then TARGETS=("$@"); else TARGETS=("${ALL_TARGETS[@]}"); fi
TRIPLE=$(rustc -vV 2>/dev/null | sed -n 's/^host: //p')

fail_setup() {
    echo "fuzz: setup failed: $1" >&2
    echo "fuzz: 0 passed, ${#TARGETS[@]} failed"
    exit 1
}

[ -n "$TRIPLE" ] || fail_setup "rustc not found"
# libfuzzer-sys compiles libFuzzer's C++ sources with the cc crate.
command -v "${CXX:-c++}" >/dev/null || fail_setup "no C++ compiler (${CXX:-c++}) to build libFuzzer; install g++ or clang"
for t in "${TARGETS[@]}"; do
    [ -f "fuzz_targets/$t.rs" ] || fail_setup "no fuzz target '$t' (targets: ${ALL_TARGETS[*]})"
done

# What `cargo fuzz build` passes (sanitizer coverage: 8-bit counters, PC table, comparison
# tracing, stack depth), all stable `-C` options; no sanitizer (-Zsanitizer is nightly-only).
# --target keeps these flags off build scripts and proc macros, which must not be instrumented.
export RUSTFLAGS="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4 \
-Cllvm-args=-sanitizer-coverage-inline-8bit-counters -Cllvm-args=-sanitizer-coverage-pc-table \
-Cllvm-args=-sanitizer-coverage-trace-compares -Cllvm-args=-sanitizer-coverage-stack-depth --cfg fuzzing"
mkdir -p target/logs
bins=()
for t in "${TARGETS[@]}"; do bins+=(--bin "$t"); done
echo "fuzz: building ${#TARGETS[@]} target(s) (release, instrumented; log fuzz/target/logs/build.log)"
if ! cargo build --release --locked --target "$TRIPLE" --target-dir "$FUZZ/target" "${bins[@]}" >target/logs/build.log 2>&1; then
    tail -n 30 target/logs/build.log >&2
    fail_setup "cargo build of the fuzz targets failed (log above)"
fi


# The pfm target's scratch file (fuzz_targets/pfm.rs): in memory where /dev/shm exists.
ENVQUAD_FUZZ_SCRATCH=$(mktemp -d /dev/shm/envquad-fuzz.XXXXXX 2>/dev/null || mktemp -d)
export ENVQUAD_FUZZ_SCRATCH
trap 'rm -rf "$ENVQUAD_FUZZ_SCRATCH"' EXIT

passed=0
failed=0
for t in "${TARGETS[@]}"; do
    mkdir -p "target/corpus/$t" "target/artifacts/$t"
    if [ -n "$RUNS" ]; then limit=(-runs="$RUNS"); else limit=(-max_total_time="$SECONDS_EACH"); fi
    log=target/logs/$t.log
    # exr also starts from the OpenEXR test fixtures (every compression, tiled files).
    seeds=("corpus/$t")
    [ "$t" = exr ] && seeds+=("$ROOT/crates/envquad/tests/io_fixtures")
    # One thread for exr's block decompressor: the machine's cores are shared.
    RAYON_NUM_THREADS=1 "target/$TRIPLE/release/$t" "${limit[@]}" -timeout="$TIMEOUT" -rss_limit_mb="$RSS_MB" \
        -malloc_limit_mb="$RSS_MB" -print_final_stats=1 -artifact_prefix="target/artifacts/$t/" \
        "target/corpus/$t" "${seeds[@]}" >"$log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    secs=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -n 1)
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -n 1)
    if [ "$rc" -eq 0 ]; then
        passed=$((passed + 1))
        echo "fuzz $t: ok, ${runs:-?} runs (${secs:-?}/s), ${cov:-cov: ?}, corpus $(ls "target/corpus/$t" | wc -l) new inputs"
    else
        failed=$((failed + 1))
        echo "fuzz $t: FAILED (exit $rc) after ${runs:-?} runs; input: $(ls -t "target/artifacts/$t" | head -n 1 | sed "s|^|fuzz/target/artifacts/$t/|")"
        grep -m 1 -E "panicked at|ERROR: libFuzzer|SUMMARY" "$log" | sed 's/^/    /'
        grep -A 12 -m 1 "panicked at" "$log" | sed 's/^/    /' | head -n 14
        echo "    full log: fuzz/$log"
    fi
done
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
