#!/usr/bin/env bash
# Regenerates the seed corpora under fuzz/corpus/ (docs/FUZZING.md): tiny files of every
# format and variant (fuzz/src/bin/make_seeds.rs, files gen-*), with cut-down copies of
# CC0 / public-domain data (the repository's assets/ and shared/data's teapot.ply, where
# present). A plain release build (not instrumented), in fuzz/target/release. Replaces only
# gen-* files; corpus files of other names (minimized finds) are kept.
set -euo pipefail
cd "$(dirname "$0")"
ROOT=$(cd .. && pwd)
SHARED=${ENVQUAD_SHARED:-$ROOT/../shared}
teapot=$SHARED/data/meshes/teapot.ply
[ -f "$teapot" ] || { echo "seeds: no $teapot; the PLY piece is not written" >&2; teapot=; }
cargo build --release --locked --features seeds --bin make_seeds
find corpus -name 'gen-*' -delete 2>/dev/null || true
./target/release/make_seeds corpus "$ROOT/assets/rooitou_park_1k.hdr" "$ROOT/assets/spot.obj" $teapot
for d in corpus/*/; do echo "$d: $(ls "$d" | wc -l) files, $(du -sk "$d" | cut -f1) KiB"; done
