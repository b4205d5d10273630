#!/usr/bin/env bash
# inkgraph's posed Fox against three.js r170's AnimationMixer at the same clip times, on
# the same camera (mask.js frames every pose of the clip as inkgraph's `fit` does).
# Needs /usr/bin/chromium (`apt-get install chromium`), `npm install` here, python3 with
# numpy and PIL, and a built inkgraph (INK=path, default: the release binary).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
INK=${INK:-$ROOT/target/release/inkgraph}
FOX=$ROOT/assets/Fox.glb
CASES="rest@0 Walk@0 Walk@0.4 Walk@0.6 Run@0.3 Survey@1.0"
OUT=${OUT:-$HERE/out}
mkdir -p "$OUT/ink" "$OUT/three" "$OUT/sheets"
for c in $CASES; do
  clip=${c%@*}; t=${c#*@}; a=(); [ "$clip" = rest ] || a=(--animation "$clip" --time "$t")
  # Without the antialias node: hard edges, as three.js draws them.
  for be in vulkan gl; do
    WGPU_BACKEND=$be "$INK" render "$HERE/basic_noaa.ron" --model "$FOX" "${a[@]}" \
      --size 256x256 -o "$OUT/ink/${be}_${clip}_${t}.png"
  done
done
(cd "$HERE" && node mask.mjs --model "$FOX" --cases "$(echo $CASES | tr ' ' ,)" --size 256 \
  --frame clip --out "$OUT/three")
for c in $CASES; do
  k="${c%@*}_${c#*@}"
  for be in vulkan gl; do
    python3 "$HERE/compare.py" "$OUT/ink/${be}_$k.png" "$OUT/three/three_${k}_clip.png" \
      "$OUT/sheets/${be}_$k.png"
  done
done
