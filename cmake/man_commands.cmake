# cmake -DUAVFORM=<binary> -DOUT=<file.h2m> -P man_commands.cmake
# Writes the man page's COMMANDS section (a help2man include file): every
# command's and subcommand's own --help, so `man uavform` holds every option.
set(commands simulate render run figures compare snapshot study "study merge" "study scene" "study slurm")
set(text "[COMMANDS]\n")
foreach(c IN LISTS commands)
  separate_arguments(args UNIX_COMMAND "${c}")
  execute_process(COMMAND ${UAVFORM} ${args} --help OUTPUT_VARIABLE help RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "uavform ${c} --help failed (${rc})")
  endif()
  # roff: a leading dot or quote would be a request; backslashes escape.
  string(REPLACE "\\" "\\\\" help "${help}")
  string(REGEX REPLACE "\n([.'])" "\n\\\\&\\1" help "${help}")
  string(APPEND text ".SS \"uavform ${c}\"\n.nf\n${help}.fi\n")
endforeach()
file(WRITE ${OUT} "${text}")
