#!/usr/bin/env bash
# Sets up (the Debian packages building and running need: setup.sh run),
# builds the uavform binary alone (not the tests and benchmarks), and runs
# uavform's main job on the built-in default scene (the paper's scenario).
# Extra arguments go to `uavform run`, e.g. `scripts/run.sh scenes/vee_nine.toml`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh run
cmake --preset release >/dev/null
cmake --build --preset release --target uavform
./build/uavform run "$@"
