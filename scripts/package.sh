#!/usr/bin/env bash
# Builds the Debian package of uavform: sets up (Debian packages), builds the
# release binary and its man page, and runs CPack (cmake/install.cmake) into
# build/package/uavform_<version>_amd64.deb, whose path it prints last.
# Install it with: apt-get install ./build/package/uavform_*.deb
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh run
cmake --preset release > /dev/null
cmake --build --preset release --target uavform uavform_man
mkdir -p build/package
rm -f build/package/uavform_*.deb
(cd build && cpack -G DEB > package/cpack.log 2>&1 || { cat package/cpack.log >&2; exit 1; })
ls build/package/uavform_*.deb
