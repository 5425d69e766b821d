# Runs COMMAND (a ;-list) and passes when it ends non-zero within TIMEOUT seconds and its output
# holds MESSAGE exactly once: the fault-injection check of mpi_binary_swap --fail-rank.
# cmake -DCOMMAND="mpiexec;-n;3;...;--fail-rank;1" -DMESSAGE="injected failure" -DTIMEOUT=20 -P <this>
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT ${TIMEOUT})
set(all "${out}${err}")
message("${all}")
if(rc EQUAL 0)
  message(FATAL_ERROR "expected a non-zero exit, got 0")
endif()
if(NOT rc MATCHES "^[0-9]+$")
  message(FATAL_ERROR "did not end by itself: ${rc}")  # e.g. "Process terminated due to timeout"
endif()
string(REGEX MATCHALL "${MESSAGE}" hits "${all}")
list(LENGTH hits count)
if(NOT count EQUAL 1)
  message(FATAL_ERROR "expected \"${MESSAGE}\" once, found it ${count} times")
endif()
