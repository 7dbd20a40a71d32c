# bash completion for uavform: its commands, their subcommands, options and
# option choices, read from the binary's own --help (CLI11's layout), so the
# completion never lags behind the binary it completes. Installed as
# share/bash-completion/completions/uavform; `source` it to try it.

# The words of one help page: kind "commands" (the Subcommands: section),
# "options" (every -x and --long), or "choices OPTION" (the {a,b,c} of an
# option's type). $_uavform_bin is the binary being completed.
_uavform_help_words() {
  local kind=$1 option=
  shift
  if [[ $kind == choices ]]; then
    option=$1
    shift
  fi
  local help
  help=$("$_uavform_bin" "$@" --help 2>/dev/null) || return 0
  case $kind in
    commands) sed -n '/^Subcommands:/,/^$/s/^  \([a-z][-a-z0-9]*\) .*/\1/p' <<<"$help" ;;
    options) sed -n 's/^  \{1,\}\(-[-A-Za-z0-9,]*\).*/\1/p' <<<"$help" | tr ',' '\n' | grep -e '^-' || true ;;
    choices) sed -n "s/^ *\(-[A-Za-z],\)\{0,1\}$option [A-Z]*:{\([^}]*\)}.*/\2/p" <<<"$help" | tr ',' ' ' ;;
  esac
}

# The shipped studies' names: studies/*.toml where the binary looks for
# them (io/data_files.hpp): $UAVFORM_DATA_DIR, beside the binary, the build tree.
_uavform_studies() {
  local exe dir f
  exe=$(readlink -f "$(type -P "$_uavform_bin" 2> /dev/null || echo "$_uavform_bin")" 2> /dev/null) || return 0
  for dir in ${UAVFORM_DATA_DIR:+"$UAVFORM_DATA_DIR"} "${exe%/*}/../share/uavform" "${exe%/*}/share/uavform"; do
    for f in "$dir"/studies/*.toml; do
      [[ -f $f ]] && f=${f##*/} && echo "${f%.toml}"
    done
  done
}

_uavform() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=
  ((COMP_CWORD > 0)) && prev=${COMP_WORDS[COMP_CWORD - 1]}
  # --view=r: bash splits it at the "=" (COMP_WORDBREAKS) into --view, =, r.
  if [[ $prev == "=" ]] && ((COMP_CWORD > 1)); then
    prev=${COMP_WORDS[COMP_CWORD - 2]}
  elif [[ $cur == "=" ]]; then
    prev=${COMP_WORDS[COMP_CWORD - 1]}
    cur=
  fi
  local _uavform_bin=${COMP_WORDS[0]}
  _uavform_bin=${_uavform_bin/#\~/$HOME}
  local path=() subs w i
  subs=$(_uavform_help_words commands)
  for ((i = 1; i < COMP_CWORD; i++)); do
    w=${COMP_WORDS[i]}
    if [[ -n $w && $'\n'$subs$'\n' == *$'\n'$w$'\n'* ]]; then
      path+=("$w")
      subs=$(_uavform_help_words commands "${path[@]}")
    fi
  done
  COMPREPLY=()
  if [[ $prev == -* && $cur != -* ]]; then
    local choices
    choices=$(_uavform_help_words choices "$prev" "${path[@]}")
    if [[ -n $choices ]]; then
      mapfile -t COMPREPLY < <(compgen -W "$choices" -- "$cur" || true)
      return 0
    fi
  fi
  if [[ $cur == -* ]]; then
    mapfile -t COMPREPLY < <(compgen -W "$(_uavform_help_words options "${path[@]}")" -- "$cur" || true)
  elif ((${#path[@]} == 0)); then
    mapfile -t COMPREPLY < <(compgen -W "$subs" -- "$cur" || true)  # only a command comes first
  else
    # A subcommand, a shipped study's name, or a file: scenes, run folders, studies.
    local names=
    [[ ${path[*]} == study || ${path[*]} == "study slurm" ]] && names=$(_uavform_studies)
    mapfile -t COMPREPLY < <(compgen -W "$subs $names" -- "$cur" || true; compgen -f -- "$cur" || true)
  fi
  return 0
}

complete -o filenames -F _uavform uavform
