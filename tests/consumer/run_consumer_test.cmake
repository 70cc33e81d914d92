# Installs tilth into a scratch prefix, then configures, builds and runs a host project that
# uses find_package(tilth) and tilth::tilth.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGV}")
  endif()
endfunction()
run(${CMAKE_COMMAND} -S ${TILTH_SOURCE_DIR} -B ${WORK_DIR}/tilth-build -DCMAKE_INSTALL_PREFIX=${prefix}
    -DTILTH_BUILD_TESTS=OFF -DTILTH_BUILD_EXAMPLES=OFF -DTILTH_BUILD_BENCH=OFF)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/tilth-build)
run(${CMAKE_COMMAND} -S ${TILTH_SOURCE_DIR}/tests/consumer/project -B ${WORK_DIR}/app-build
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O0")
# (Unoptimised: the test is about the package and its flags, not the speed.)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/app-build --parallel 2)
run(${WORK_DIR}/app-build/consumer)
run(${WORK_DIR}/app-build/consumer_strict_math)
