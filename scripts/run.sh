#!/usr/bin/env bash
# Sets up (Debian packages), builds, and runs uavform's main job on the
# built-in default scene (the paper's scenario). Extra arguments go to
# `uavform run`, e.g. `scripts/run.sh scenes/vee_nine.toml`.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release >/dev/null
cmake --build --preset release
./build/uavform run "$@"
