#!/usr/bin/env bash
# Sets up (Debian packages), builds and runs the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release
cmake --build --preset release
status=0
ctest --preset release "$@" || status=$?
# A skipped test prints its reason only with ctest -V: say why the Slurm
# tests were skipped (scripts/slurm-cluster.sh could not start a cluster).
if [ -f build/Testing/Temporary/LastTest.log ]; then
  grep -o -m 1 'this machine cannot run a Slurm cluster: .*' build/Testing/Temporary/LastTest.log |
    sed 's/^/test.sh: the slurm tests were skipped: /' || true
fi
exit $status
