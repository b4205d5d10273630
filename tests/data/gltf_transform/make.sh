#!/usr/bin/env bash
# Remakes the fixtures in this folder from the shipped models, with glTF-Transform 4.5.1:
#   mkdir -p /work/tools && (cd /work/tools && npm install @gltf-transform/cli@4.5.1)
#   GLTF_TRANSFORM=/work/tools/node_modules/.bin/gltf-transform bash tests/data/gltf_transform/make.sh
# Run from the repository root. The outputs are deterministic for one version of the tool.
set -euo pipefail
t="${GLTF_TRANSFORM:-gltf-transform}"
out=tests/data/gltf_transform
box=assets/BoxTextured/BoxTextured.gltf
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The small Fox every Fox fixture is made from (and compared with): its texture at
# 64x64 and its vertices welded, 91 KB instead of 163 KB.
"$t" resize assets/Fox.glb "$tmp/fox_64.glb" --width 64 --height 64
"$t" weld "$tmp/fox_64.glb" "$out/fox.glb"
# One fixture per row of issue #35's table.
"$t" quantize "$out/fox.glb" "$out/fox_quantize.glb"
"$t" meshopt "$out/fox.glb" "$out/fox_meshopt.glb"
"$t" optimize "$out/fox.glb" "$out/fox_optimize.glb"
"$t" weld "$box" "$tmp/box_weld.glb"
"$t" unlit "$tmp/box_weld.glb" "$out/box_weld_unlit.glb"
"$t" quantize "$box" "$out/box_quantize.glb"
"$t" meshopt "$box" "$out/box_meshopt.glb"
"$t" draco "$box" "$out/box_draco.glb"
"$t" webp "$box" "$out/box_webp.glb"
# The same, lossless: what decoding WebP must give back exactly.
"$t" webp "$box" "$out/box_webp_lossless.glb" --lossless
