# Runs the host's and the target's ut_arch_dump and compares their outputs with the host's.
# -DHOST= -DTARGET= [-DEMULATOR=] -DWORK=
execute_process(COMMAND ${HOST} OUTPUT_FILE ${WORK}/arch-host.txt RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "host ${HOST} failed: ${rc}")
endif()
execute_process(COMMAND ${EMULATOR} ${TARGET} OUTPUT_FILE ${WORK}/arch-target.txt RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "target ${TARGET} failed: ${rc}")
endif()
execute_process(COMMAND ${HOST} --compare ${WORK}/arch-host.txt ${WORK}/arch-target.txt RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the target's numbers differ from the host's beyond tolerance")
endif()
