# Runs COMMAND (a ;-list) and checks its exit status is EXPECT_RC and, if given, that stderr
# matches EXPECT_STDERR. Used for the programs' contracts on bad input (exit status 2).
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL EXPECT_RC)
  message(FATAL_ERROR "exit status ${rc}, expected ${EXPECT_RC}\nstdout: ${out}\nstderr: ${err}")
endif()
if(DEFINED EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "stderr does not match '${EXPECT_STDERR}':\n${err}")
endif()
string(REGEX MATCHALL "\n" lines "${err}")
list(LENGTH lines line_count)
if(EXPECT_RC EQUAL 2 AND NOT line_count EQUAL 1)
  message(FATAL_ERROR "expected one error line, got ${line_count}:\n${err}")
endif()
