#!/usr/bin/env bash
# Regenerates docs/RESULTS.md and docs/results/ (CSV, plots, Figure 6 renders) from the shared
# maps and meshes: envquad's rules against median cut, variance minimization and Monte Carlo,
# in one `envquad compare` run. About 4 minutes on 2 cores.
#
#   bash scripts/results.sh              run everything, then assemble docs/RESULTS.md
#   bash scripts/results.sh --assemble   only re-assemble RESULTS.md from docs/results/
#
# Sections written by hand from the numbers of other commands (each names its command) live in
# docs/results/ and are copied in verbatim: findings.md after the run's header, shadowed.md
# (`envquad bench --quality`, raw output in shadowed_quality/), balanced.md and budget.md (raw output of
# `bench --quality --realtime` in realtime/) at the end. A run
# keeps them (and shadowed_quality/, realtime/); everything else in RESULTS.md is produced here.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=docs/results
MAPS_SHORT=(rooitou_park st_fagans_interior forest_slope studio_small_03 venice_sunset)

if [ "${1:-}" != "--assemble" ]; then
    D=${ENVQUAD_SHARED_DATA:-../shared/data}
    if [ ! -d "$D/hdri" ]; then
        echo "results: the shared data ($D) is not here; set ENVQUAD_SHARED_DATA" >&2
        exit 1
    fi
    cargo build --release -p envquad-cli --locked
    B=target/release/envquad
    TMP=$(mktemp -d target/results.XXXXXX)
    MAPS=()
    for m in "${MAPS_SHORT[@]}"; do MAPS+=("$D/hdri/${m}_1k.hdr"); done
    CMD=(compare "${MAPS[@]}" -n 16,32,64,128,256,512,1024 --large --render
         --render-scene "$D/meshes/bunny.ply,$D/hdri/st_fagans_interior_1k.hdr"
         --render-scene "$D/meshes/dragon_res3.ply,$D/hdri/immenstadter_horn_1k.hdr"
         --out "$TMP" -q)
    start=$(date +%s)
    "$B" "${CMD[@]}"
    secs=$(( $(date +%s) - start ))
    # Keep what a reader needs: CSV, plots, the renders' PNG and JSON (the EXRs stay out of git).
    find "$TMP/renders" -name '*.exr' -delete
    sed -i "s|$TMP|docs/results|g" "$TMP/summary.md"
    commit=$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- crates Cargo.lock || echo "+local changes")
    cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ //')
    {
        echo "Produced by \`bash scripts/results.sh\` on $(date -u +%Y-%m-%d) at commit $commit, on $cpu,"
        echo "$(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo), load average before the run $(cut -d' ' -f1-3 /proc/loadavg); $secs s wall clock. The run:"
        echo
        echo '```sh'
        echo "target/release/envquad ${CMD[*]}" | sed "s|$TMP|docs/results|"
        echo '```'
    } > "$TMP/run.md"
    mkdir -p "$OUT"
    for kept in findings.md shadowed.md balanced.md budget.md shadowed_quality realtime; do
        if [ -e "$OUT/$kept" ]; then cp -r "$OUT/$kept" "$TMP/"; fi
    done
    rm -rf "$OUT.old"; mv "$OUT" "$OUT.old"; mv "$TMP" "$OUT"; rm -rf "$OUT.old"
fi

{
    echo "# Results: envquad against the peers"
    echo
    cat "$OUT/run.md"
    echo
    echo "Data: [quality.csv](results/quality.csv) (every map, method and N), [slopes.csv](results/slopes.csv),"
    echo "[figure5.csv](results/figure5.csv), [large.csv](results/large.csv), [render.csv](results/render.csv);"
    echo "plots in [results/plots/](results/plots/) (PNG and SVG); renders in [results/renders/](results/renders/)."
    echo "Metrics are those of \`envquad eval\` (crate docs of \`envquad::eval\`): max‖B‖ in Rec. 709"
    echo "luminance × sr, the ratio to the lower bound max(Σ‖B‖/N, heaviest pixel), the largest decentration of"
    echo "the Voronoi cells of the directions, and the RMS / max relative error of the unshadowed irradiance at"
    echo "4096 spherical Fibonacci normals against the exact per-pixel sum."
    echo
    if [ -f "$OUT/findings.md" ]; then cat "$OUT/findings.md"; echo; fi
    cat "$OUT/summary.md"
    echo
    echo "## Plots"
    echo
    for m in "${MAPS_SHORT[@]}"; do
        echo "### ${m}_1k"
        echo
        for p in max_weight irradiance decentration build_time figure5_weight figure5_decentration; do
            echo "![${m} ${p}](results/plots/${m}_1k_${p}.png)"
        done
        echo
    done
    for section in shadowed.md balanced.md budget.md; do
        if [ -f "$OUT/$section" ]; then cat "$OUT/$section"; echo; fi
    done
} > docs/RESULTS.md.tmp
mv docs/RESULTS.md.tmp docs/RESULTS.md
echo "results: wrote docs/RESULTS.md from $OUT/"
