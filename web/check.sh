#!/usr/bin/env bash
# The browser page, run by .ci/run: built (the kernel to wasm32-unknown-unknown, build.sh),
# opened in Debian's Chromium headless by playwright-core (test.mjs), which checks it and
# writes out/report.txt and the screenshot out/pressed.png. Needs the rustup target, Node.js
# and /usr/bin/chromium (CHROMIUM=path for another).
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund --silent
bash build.sh
node test.mjs
