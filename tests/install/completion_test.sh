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
# being completed (empty after a trailing space). Words are split as bash
# splits them for completion: at spaces, and around "=" (COMP_WORDBREAKS),
# so --view=r is the three words --view, = and r.
expect() {
  local line=${1//=/ = }
  [[ $1 == *= ]] && line=${line% }
  read -r -a COMP_WORDS <<<"$line"
  [[ $line == *" " ]] && COMP_WORDS+=("")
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
expect "uavform run --vi" "--view"
expect "uavform run --no-v" "--no-video"
expect "uavform render --vi" "--video --view"
expect "uavform run --view " "inertial relative both"
expect "uavform run --view r" "relative"
expect "uavform render --camera " "auto chase top side"
expect "uavform render --backend o" "osmesa"
expect "uavform study m" "merge methods_compare"
expect "uavform study paper_r" "paper_robustness paper_robustness_safe"
expect "uavform study slurm paper_g" "paper_gains"
expect "uavform run --view=r" "relative"
expect "uavform render --camera=" "auto chase top side"
expect "uavform study merge --k" "--keep --keep-by"
expect "uavform study slurm --sub" "--submit"
expect "uavform --help study scene --o" "--out"
touch simulate_notes.txt
expect "uavform si" "simulate"  # only commands come first, no file
# After an option without choices, file names (none here) and commands.
touch scene.toml
expect "uavform simulate --out x sc" "scene.toml"
[ "$failures" -eq 0 ] || exit 1
echo "completion_test: passed"
