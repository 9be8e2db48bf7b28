#!/bin/sh
# Builds the skill and runs its conformance cases on both simulated robots.
#   ./test.sh                  both robots
#   ./test.sh --robots pr2     one robot
# SKILLHOST names the skillhost binary (default: `skillhost` on PATH).
set -e
cd "$(dirname "$0")"
rustup target add wasm32-wasip2 >/dev/null 2>&1 || true
cargo build --release --target wasm32-wasip2
"${SKILLHOST:-skillhost}" conformance \
    "${CARGO_TARGET_DIR:-target}/wasm32-wasip2/release/{{crate}}.wasm" \
    --cases conformance.toml "$@"
