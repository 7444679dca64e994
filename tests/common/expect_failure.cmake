# A command-line tool must refuse bad input with its own message and exit code, not crash.
# Usage: cmake -DCMD=<;-list> -DREGEX=<regex> [-DEXIT=<code>] -P expect_failure.cmake
# Passes when the command exits with a code in 1..125 (EXIT if given) and its output
# (stdout and stderr together) matches REGEX; a signal, a zero exit or another message fails.
if(NOT DEFINED CMD OR NOT DEFINED REGEX)
  message(FATAL_ERROR "expect_failure.cmake needs -DCMD and -DREGEX")
endif()
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "the command died (${rc}) instead of refusing:\n${all}")
endif()
if(rc EQUAL 0 OR rc GREATER 125)
  message(FATAL_ERROR "exit code ${rc}, expected a refusal (1..125):\n${all}")
endif()
if(DEFINED EXIT AND NOT rc EQUAL EXIT)
  message(FATAL_ERROR "exit code ${rc}, expected ${EXIT}:\n${all}")
endif()
if(NOT all MATCHES "${REGEX}")
  message(FATAL_ERROR "the message does not match '${REGEX}':\n${all}")
endif()
