#!/usr/bin/env bash
# The Debian package (scripts/package.sh, CPack): built, inspected, and, when
# run as root, installed with apt-get, run from an empty folder and removed.
# Called by .ci/run after the test suite.
set -euo pipefail
cd "$(dirname "$0")/../.."
fail() {
  echo "deb_test: FAIL: $*" >&2
  exit 1
}
# Built under a private umask, as some admins have: the package's folders
# must still be readable by everyone.
deb=$(umask 077 && bash scripts/package.sh | tail -1)
[ -f "$deb" ] || fail "scripts/package.sh made no package ($deb)"
echo "deb_test: $deb ($(du -k "$deb" | cut -f1) kB)"

info=$(dpkg-deb --info "$deb")
depends=$(dpkg-deb --field "$deb" Depends)
recommends=$(dpkg-deb --field "$deb" Recommends)
version=$(dpkg-deb --field "$deb" Version)
echo "deb_test: Depends: $depends"
echo "deb_test: Recommends: $recommends"
# Computed from the binary (dpkg-shlibdeps): the libraries it links.
for lib in libassimp5 libsundials-cvode6 libsundials-arkode5 libpng16-16 libfreetype6 libplplotcxx15 libstdc++6 libc6; do
  [[ ", $depends," == *", $lib "* || ", $depends," == *", $lib,"* ]] || fail "Depends lacks $lib: $depends"
done
[[ $depends == *fonts-dejavu-core* ]] || fail "Depends lacks the font: $depends"
[[ $depends == *plplot-driver-cairo* ]] || fail "Depends lacks PLplot's cairo driver (the figures): $depends"
for p in libosmesa6 libegl1 ffmpeg; do
  [[ $recommends == *"$p"* ]] || fail "Recommends lacks $p: $recommends"
  [[ $depends != *"$p"* ]] || fail "$p is a Depends; it is loaded at run time and only recommended"
done
[[ $info == *"Section: science"* ]] || fail "no Section in: $info"

private=$(dpkg-deb --contents "$deb" | awk '$1 ~ /^d/ && $1 != "drwxr-xr-x" {print $1, $6}')
[ -z "$private" ] || fail "folders of the package others cannot read: $private"
contents=$(dpkg-deb --contents "$deb" | awk '{print $6}')
for f in ./usr/bin/uavform ./usr/share/man/man1/uavform.1.gz ./usr/share/bash-completion/completions/uavform \
  ./usr/share/uavform/studies/paper_robustness.toml ./usr/share/uavform/scenes/paper_hexagon.toml \
  ./usr/share/doc/uavform/README.md; do
  grep -qxF "$f" <<<"$contents" || fail "the package does not hold $f"
done
[ "$(grep -c '^\./usr/bin/.' <<<"$contents")" -eq 1 ] || fail "the package holds other programs: $(grep '^\./usr/bin/' <<<"$contents")"
if grep -E '(_tests?|bench|fuzz|make_mesh|gtest|golden)' <<<"$contents"; then fail "the package holds tests or benchmarks"; fi

if [ "$(id -u)" -ne 0 ]; then
  echo "deb_test: skipped installing the package: apt-get install needs root"
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get install -y -qq "./$deb" > /tmp/uavform-deb-install.log 2>&1 || fail "apt-get install: $(tail -3 /tmp/uavform-deb-install.log)"
trap 'apt-get remove -y -qq uavform > /dev/null 2>&1 || true' EXIT
[ "$(command -v uavform)" = /usr/bin/uavform ] || fail "uavform is not /usr/bin/uavform on PATH after install: $(command -v uavform)"
got=$(uavform --version)
[ "$got" = "uavform $version" ] || fail "uavform --version says \"$got\", the package is $version"
work=$(mktemp -d)
(cd "$work" && uavform run --size 160x90 --fps 0.5 > run.log 2>&1) || fail "uavform run: $(tail -3 "$work/run.log")"
[ -s "$work/out/paper_hexagon/inertial.png" ] || fail "uavform run wrote no still"
(cd "$work" && uavform study paper_gains --shard 0/960 --out st > study.log 2>&1) || fail "uavform study paper_gains: $(tail -3 "$work/study.log")"
man -w uavform > /dev/null 2>&1 || [ -f /usr/share/man/man1/uavform.1.gz ] || fail "no man page"
rm -rf "$work"
apt-get remove -y -qq uavform > /dev/null 2>&1 || fail "apt-get remove uavform"
trap - EXIT
[ ! -e /usr/bin/uavform ] || fail "/usr/bin/uavform is still there after apt-get remove"
echo "deb_test: installed, ran uavform --version ($got), run and study from an empty folder, removed"
