#!/usr/bin/env bash
# The budget build's speed (docs/results/budget.md, "Build speed"): `envquad build MAP --lights K
# --residual sh2` on every shared 1k map for K = 1, 2, 4, 8, 16, three fresh processes each, and
# per K the mean and the largest over the maps of each map's median of the three
# `stats.build_seconds` (the build itself: from the loaded map to the rule and residual, all
# cores). Timings on a shared host vary with its load; the instruction counts in budget.md
# (callgrind, --threads 1) do not. About a minute.
#
#   bash scripts/budget_speed.sh        uses target/release/envquad (cargo build --release first)
set -euo pipefail
cd "$(dirname "$0")/.."
D=${ENVQUAD_SHARED_DATA:-../shared/data}
bin=target/release/envquad
[ -x "$bin" ] || { echo "scripts/budget_speed.sh: build $bin first (cargo build --release)" >&2; exit 1; }
ls "$D"/hdri/*_1k.hdr >/dev/null 2>&1 || { echo "scripts/budget_speed.sh: no maps in $D/hdri (set ENVQUAD_SHARED_DATA)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for k in 1 2 4 8 16; do
    for map in "$D"/hdri/*_1k.hdr; do
        for run in 1 2 3; do
            "$bin" build "$map" --lights "$k" --residual sh2 -o "$tmp/rule.json" >/dev/null 2>&1
            python3 -c "import json, sys; print($k, json.load(open(sys.argv[1]))['stats']['build_seconds'], sys.argv[2])" "$tmp/rule.json" "$(basename "$map")"
        done
    done
done | python3 -c "
import collections, sys
runs = collections.defaultdict(lambda: collections.defaultdict(list))
for line in sys.stdin:
    k, t, name = line.split()
    runs[int(k)][name].append(float(t))
print('| K | mean of the maps | slowest map | its median |')
print('|---|---|---|---|')
for k in sorted(runs):
    med = {name: sorted(v)[len(v) // 2] for name, v in runs[k].items()}
    slow = max(med, key=med.get)
    print(f'| {k} | {sum(med.values()) / len(med):.3f} s | {slow.removesuffix(\"_1k.hdr\")} | {med[slow]:.3f} s |')
"
