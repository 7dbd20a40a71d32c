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

_uavform() {
  local cur=${COMP_WORDS[COMP_CWORD]} prev=
  ((COMP_CWORD > 0)) && prev=${COMP_WORDS[COMP_CWORD - 1]}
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
  else
    # A subcommand, or a file: scenes, run folders, studies.
    mapfile -t COMPREPLY < <(compgen -W "$subs" -- "$cur" || true; compgen -f -- "$cur" || true)
  fi
  return 0
}

complete -o filenames -F _uavform uavform
