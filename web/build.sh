#!/usr/bin/env bash
# Builds the page into web/dist: the kernel compiled to wasm32-unknown-unknown beside
# www/index.html and www/main.js. Serve it with `python3 -m http.server -d web/dist 8000`.
set -euo pipefail
cd "$(dirname "$0")"
cargo build -q --release --target wasm32-unknown-unknown
mkdir -p dist
cp www/index.html www/main.js dist/
cp "${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/release/springmesh_web.wasm" dist/
echo "web/dist: $(wc -c < dist/springmesh_web.wasm) B of WebAssembly"
