#!/usr/bin/env bash
# The installed uavform works without the checkout it was built from:
# `cmake --install` into a temporary prefix, the prefix copied elsewhere and
# the original removed, then, from empty folders with a clean environment,
# `uavform run` of the built-in scene at a small size and a shard of a
# shipped study by name. Their outputs must equal, byte for byte, those of
# the build tree's binary given the same commands, wall-clock times excepted
# (summary.json's wall_time_s, the report's "simulated ... in N s", a study's
# timings.csv). No path of the source or build tree may remain in the
# installed binary, and what is installed is the binary, its data, docs, man
# page and completion: no test, benchmark or tool.
#
# Usage: install_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$(realpath "$1")
build=$(realpath "$2")
work=$(mktemp -d "${TMPDIR:-/tmp}/uavform-install.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() {
  echo "install_test: FAIL: $*" >&2
  exit 1
}

# Under a private umask, as some admins have: the folders must still be
# readable by everyone.
(umask 077 && cmake --install "$build" --prefix "$work/prefix" > "$work/install.log") ||
  fail "cmake --install: $(tail -3 "$work/install.log")"
cp -a "$work/prefix" "$work/moved"
rm -rf "$work/prefix"
root=$work/moved
bin=$root/bin/uavform

for f in bin/uavform share/man/man1/uavform.1.gz share/bash-completion/completions/uavform \
  share/uavform/studies/paper_robustness.toml share/uavform/scenes/paper_hexagon.toml \
  share/uavform/assets/cessna172_0p35.glb share/doc/uavform/README.md share/doc/uavform/docs/scene-format.md; do
  [ -f "$root/$f" ] || fail "$f is not installed"
done
extra=$(cd "$root" && find . -type f | grep -v -E '^\./(bin/uavform|share/(uavform|doc/uavform)/.*|share/man/man1/uavform\.1\.gz|share/bash-completion/completions/uavform)$' || true)
[ -z "$extra" ] || fail "installed files that are not uavform's: $extra"
private=$(find "$root" -mindepth 1 -type d ! -perm -755)
[ -z "$private" ] || fail "installed under umask 077, folders others cannot read: $private"
zcat "$root/share/man/man1/uavform.1.gz" | grep -q '^\.SS "uavform study merge"' || fail "the man page has no section for study merge"

if strings -a "$bin" | grep -F -e "$src" -e "$build" > "$work/paths.txt"; then
  fail "the installed binary holds paths of the build machine: $(head -3 "$work/paths.txt")"
fi

# Runs "$@" with the source and build trees out of reach: in a private mount
# namespace with an empty tmpfs over each (root, as in CI), else as it is,
# relying on the copy of the prefix and the strings check (said once).
hidden() {
  if unshare --mount --propagation private true 2> /dev/null; then
    unshare --mount --propagation private sh -c \
      'mount -t tmpfs none "$0" && { case "$1" in "$0"/*) ;; *) mount -t tmpfs none "$1" ;; esac; } && shift && exec "$@"' \
      "$src" "$build" "$@"
  else
    [ -n "${said_hidden:-}" ] || echo "install_test: cannot hide the source and build trees (unshare --mount needs root)"
    said_hidden=1
    "$@"
  fi
}

# The same command, from an empty folder, with the installed and the build
# tree's binary, each found as `uavform` on PATH (summary.json records the
# command line); a clean environment, so nothing points back at the checkout.
run_both() {
  local name=$1
  shift
  mkdir -p "$work/installed/$name" "$work/built/$name"
  (cd "$work/installed/$name" && hidden env -i PATH="$root/bin:/usr/bin:/bin" HOME="$work" uavform "$@" > "$work/$name.installed.log" 2>&1) ||
    fail "installed uavform $*: $(tail -3 "$work/$name.installed.log")"
  (cd "$work/built/$name" && env -i PATH="$build:/usr/bin:/bin" HOME="$work" uavform "$@" > "$work/$name.built.log" 2>&1) ||
    fail "build tree's uavform $*: $(tail -3 "$work/$name.built.log")"
  local n d
  n=$(find "$work/installed/$name" -type f | wc -l)
  for d in "$work/installed/$name" "$work/built/$name"; do
    find "$d" \( -name summary.json -o -name 'report.*' \) -exec sed -i -E \
      -e 's/("wall_time_s": )[-0-9.e+]+/\1WALL/' -e 's/(simulated to [0-9.]+ s in )[0-9.]+ s/\1WALL s/' {} +
  done
  [ "$n" -gt 0 ] || fail "uavform $* wrote nothing"
  diff -r -x '*timings.csv' "$work/installed/$name" "$work/built/$name" > "$work/$name.diff" ||
    fail "uavform $*: the installed binary's outputs differ from the build tree's: $(head -5 "$work/$name.diff")"
  echo "install_test: uavform $*: $n files, identical"
}
run_both run run --size 160x90 --fps 0.5
grep -q '^  video ' "$work/run.installed.log" || fail "uavform run wrote no video: $(cat "$work/run.installed.log")"
run_both study study paper_robustness --shard 0/200 --jobs 1 --out st
[ -s "$work/installed/study/st/shards/0-of-200.csv" ] || fail "the study by name wrote no shard"
# A study's folder named as the study (--out NAME) does not hide the shipped
# study from the next shard run in the same place.
for k in 0 1; do
  (cd "$work/installed/study" && hidden env -i PATH="$root/bin:/usr/bin:/bin" uavform study paper_robustness \
    --shard $k/400 --jobs 1 --out paper_robustness > "$work/shadow.log" 2>&1) ||
    fail "shard $k/400 into --out paper_robustness: $(tail -2 "$work/shadow.log")"
done

# A name that is not shipped: one line, naming every place looked in.
set +e
msg=$(cd "$work/installed" && hidden env -i PATH=/usr/bin:/bin "$bin" study no_such_study 2>&1)
code=$?
set -e
[ "$code" -eq 2 ] || fail "study no_such_study: exit $code, expected 2 ($msg)"
[ "$(printf '%s\n' "$msg" | wc -l)" -eq 1 ] || fail "study no_such_study: more than one line: $msg"
case $msg in
  *"\$UAVFORM_DATA_DIR (not set), $root/share/uavform") ;;
  *) fail "study no_such_study does not name every place it looked: $msg" ;;
esac
# UAVFORM_DATA_DIR comes first.
mkdir -p "$work/data/studies"
sed 's/^samples = .*/samples = 2/' "$root/share/uavform/studies/paper_robustness.toml" > "$work/data/studies/tiny.toml"
(cd "$work/installed" && hidden env -i PATH=/usr/bin:/bin UAVFORM_DATA_DIR="$work/data" "$bin" study tiny --out tiny > "$work/tiny.log" 2>&1) ||
  fail "study tiny from UAVFORM_DATA_DIR: $(tail -3 "$work/tiny.log")"
grep -q '2 variants' "$work/tiny.log" || fail "study tiny did not run the UAVFORM_DATA_DIR study: $(head -2 "$work/tiny.log")"
echo "install_test: passed"
