#!/bin/sh
# Builds the skill with componentize-py and runs its conformance cases on both
# simulated robots.
#   ./test.sh                  both robots
#   ./test.sh --robots pr2     one robot
# SKILLHOST names the skillhost binary, COMPONENTIZE_PY componentize-py (default: on PATH).
set -e
cd "$(dirname "$0")"
CPY="${COMPONENTIZE_PY:-componentize-py}"
if ! command -v "$CPY" >/dev/null 2>&1; then
    echo "componentize-py not found: pip install componentize-py=={{componentize_py}} (or set COMPONENTIZE_PY)" >&2
    exit 2
fi
mkdir -p build
"$CPY" -d "{{wit_path}}" -w skill-plugin componentize --stub-wasi app \
    -p . -p "{{sdk_python_path}}" -o build/{{crate}}.wasm
"${SKILLHOST:-skillhost}" conformance build/{{crate}}.wasm --cases conformance.toml "$@"
