#!/usr/bin/env bash
# Builds the console into static/: the Yew app as wasm (pkg/), size-optimised with wasm-opt,
# Leaflet's and topojson-client's files from their npm packages (vendor/), and the offline
# base map (basemap/: Natural Earth borders from world-atlas, US Census state and county
# lines from us-atlas, all public domain). Prints the wasm and base map sizes.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
cargo +stable build -q -p homeward-frontend --target wasm32-unknown-unknown --profile wasm-release
wasm="${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/wasm-release/homeward-frontend.wasm"
rm -rf static/pkg && mkdir -p static/pkg
wasm-bindgen --target web --no-typescript --out-dir static/pkg "$wasm"
raw=$(stat -c %s static/pkg/homeward-frontend_bg.wasm)
# --converge repeats the passes while they still shrink the file (about 1.2 KB more than one
# round); the producers and debug sections are not needed to run.
frontend/node_modules/.bin/wasm-opt -Oz --converge --strip-debug --strip-producers \
  --enable-bulk-memory --enable-nontrapping-float-to-int \
  --enable-sign-ext --enable-mutable-globals --enable-reference-types --enable-multivalue \
  static/pkg/homeward-frontend_bg.wasm -o static/pkg/homeward-frontend_bg.wasm
opt=$(stat -c %s static/pkg/homeward-frontend_bg.wasm)
rm -rf static/vendor/leaflet && mkdir -p static/vendor
cp -r frontend/node_modules/leaflet/dist static/vendor/leaflet
cp frontend/node_modules/topojson-client/dist/topojson-client.min.js static/vendor/
rm -rf static/basemap && mkdir -p static/basemap
cp frontend/node_modules/world-atlas/countries-50m.json \
   frontend/node_modules/us-atlas/states-10m.json \
   frontend/node_modules/us-atlas/counties-10m.json static/basemap/
basemap=$(cat static/basemap/*.json | wc -c)
basemap_gz=$(cat static/basemap/*.json | gzip -9 | wc -c)
echo "base map: $basemap bytes in static/basemap/ ($basemap_gz gzipped), a separate static file set"
gz=$(gzip -9c static/pkg/homeward-frontend_bg.wasm | wc -c)
echo "console wasm: $opt bytes after wasm-opt -Oz --converge (${raw} before, ${gz} gzipped; budget 1048576)"
[ "$opt" -le 1048576 ] || { echo "console wasm exceeds the 1 MiB budget" >&2; exit 1; }
