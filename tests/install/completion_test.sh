#!/usr/bin/env bash
# The bash completion (app/completion/uavform.bash) completes commands,
# subcommands, options and option choices, checked against what a user
# types and expects, with the build tree's binary as the one completed.
#
# Usage: completion_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
src=$(realpath "$1")
build=$(realpath "$2")
work=$(mktemp -d "${TMPDIR:-/tmp}/uavform-completion.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work"  # an empty folder: no file names among the candidates
# shellcheck source=../../app/completion/uavform.bash
source "$src/app/completion/uavform.bash"
complete -p uavform > /dev/null

failures=0
# expect "WORDS TYPED" "CANDIDATES EXPECTED": the last word is the one
# being completed (empty after a trailing space).
expect() {
  read -r -a COMP_WORDS <<<"$1"
  [[ $1 == *" " ]] && COMP_WORDS+=("")
  COMP_WORDS[0]=$build/uavform
  COMP_CWORD=$((${#COMP_WORDS[@]} - 1))
  _uavform
  local got
  got=$(printf '%s\n' "${COMPREPLY[@]}" | sort | tr '\n' ' ')
  local want
  want=$(printf '%s\n' $2 | sort | tr '\n' ' ')
  if [[ $got != "$want" ]]; then
    echo "completion_test: \"$1\": got [$got], expected [$want]" >&2
    failures=$((failures + 1))
  fi
}
expect "uavform " "simulate render run figures compare snapshot study"
expect "uavform s" "simulate snapshot study"
expect "uavform --v" "--version"
expect "uavform run --vi" "--video --view"
expect "uavform run --view " "inertial relative both"
expect "uavform run --view r" "relative"
expect "uavform render --camera " "auto chase top side"
expect "uavform render --backend o" "osmesa"
expect "uavform study m" "merge"
expect "uavform study merge --k" "--keep"
expect "uavform study slurm --sub" "--submit"
expect "uavform --help study scene --o" "--out"
# After an option without choices, file names (none here) and commands.
touch scene.toml
expect "uavform simulate --out x sc" "scene.toml"
[ "$failures" -eq 0 ] || exit 1
echo "completion_test: passed"
