#!/usr/bin/env bash
# The balanced rules' build time and cell equality (docs/results/balanced.md): on every shared
# 1k map and the two lat-long projection EXRs, at N = 32 and 256, `envquad build MAP -n N
# --method M --json` for median cut, incremental and balanced in one run, as a Markdown table:
# the seconds of each (`stats.build_seconds`, all cores), balanced / median cut, and balanced's
# `stats.power_max_weight_ratio` (max ‖B‖ of the power cells / max(their mean, heaviest
# remaining pixel); the issue's target ≤ 1.1), power diagrams computed, Lloyd rounds and
# single-pixel cells. Seconds follow the host's load; the diagram counts do not. About 3 minutes.
#
#   bash scripts/balanced_speed.sh       uses target/release/envquad (cargo build --release first)
set -euo pipefail
cd "$(dirname "$0")/.."
D=${ENVQUAD_SHARED_DATA:-../shared/data}
bin=target/release/envquad
[ -x "$bin" ] || { echo "scripts/balanced_speed.sh: build $bin first (cargo build --release)" >&2; exit 1; }
ls "$D"/hdri/*_1k.hdr >/dev/null 2>&1 || { echo "scripts/balanced_speed.sh: no maps in $D/hdri (set ENVQUAD_SHARED_DATA)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "| map | N | balanced s | median-cut s | incremental s | balanced / median cut | power ratio | power diagrams | Lloyd rounds | single-pixel cells |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for n in 32 256; do
    for map in "$D"/hdri/*_1k.hdr "$D"/projections/*LatLong.exr; do
        for m in median-cut incremental balanced; do
            "$bin" build "$map" -n "$n" --method "$m" -o "$tmp/rule.json" --json > "$tmp/$m.json"
        done
        python3 - "$map" "$n" "$tmp" <<'EOF'
import json, os, sys
path, n, tmp = sys.argv[1], sys.argv[2], sys.argv[3]
s = {m: json.load(open(f"{tmp}/{m}.json"))["stats"] for m in ("median-cut", "incremental", "balanced")}
name = os.path.basename(path).removesuffix("_1k.hdr").removesuffix(".exr")
if path.endswith(".exr"):
    name += " (EXR)"
b, mc, inc = s["balanced"], s["median-cut"], s["incremental"]
print(f"| {name} | {n} | {b['build_seconds']:.2f} | {mc['build_seconds']:.3f} | {inc['build_seconds']:.2f} | "
      f"{b['build_seconds'] / mc['build_seconds']:.0f}× | {b['power_max_weight_ratio']:.3f} | {b['power_evaluations']} | "
      f"{b['lloyd_rounds']} | {b['single_pixel_cells']} |")
EOF
    done
done
