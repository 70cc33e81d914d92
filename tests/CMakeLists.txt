find_package(doctest REQUIRED)
include(doctest)

add_executable(tilth-tests
  test_main.cpp
  unit/material_table_test.cpp
  unit/contact_model_test.cpp
  unit/neighbour_search_test.cpp
  unit/parameter_error_test.cpp
  unit/io_test.cpp
  unit/doe_test.cpp
  unit/doe_designs_test.cpp
  unit/doe_surface_test.cpp
  validation/hertz_impact_test.cpp
  validation/rolling_friction_test.cpp
  validation/statics_test.cpp
  validation/energy_test.cpp
  validation/stability_test.cpp
  validation/determinism_test.cpp)
target_link_libraries(tilth-tests PRIVATE tilth::tilth tilth_project_flags doctest::doctest)
target_include_directories(tilth-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(tilth-tests PRIVATE TILTH_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
doctest_discover_tests(tilth-tests ADD_LABELS 1)

# The programs answer --help and run one real case.
if(TILTH_BUILD_EXAMPLES)
  add_test(NAME program.tilth-impact.help COMMAND tilth-impact --help)
  add_test(NAME program.tilth-impact.run COMMAND tilth-impact --target wall --radius 0.002 --density 2500
           --youngs-modulus 1e8 --poisson 0.3 --speed 1 --restitution 0.5 --friction 0.3 --angle 30)
  set_tests_properties(program.tilth-impact.run PROPERTIES PASS_REGULAR_EXPRESSION "\"normal_restitution\": 0\\.(49|50)")
  add_test(NAME program.tilth-impact.bad-input COMMAND tilth-impact --radius -1 --density 2500
           --youngs-modulus 1e8 --poisson 0.3 --speed 1)
  set_tests_properties(program.tilth-impact.bad-input PROPERTIES WILL_FAIL TRUE)
  add_test(NAME program.tilth-settle.help COMMAND tilth-settle --help)
  add_test(NAME program.tilth-settle.small COMMAND tilth-settle --n 5 --steps 2000 --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/settle-small)
  set_tests_properties(program.tilth-settle.small PROPERTIES PASS_REGULAR_EXPRESSION "final coordination number")
endif()

# A host project finds the installed package and builds against tilth::tilth.
add_test(NAME consumer.find_package
  COMMAND ${CMAKE_COMMAND}
    -DTILTH_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer.find_package PROPERTIES LABELS consumer TIMEOUT 600)
