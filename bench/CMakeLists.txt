foreach(name settle dense)
  add_executable(tilth-bench-${name} ${name}.cpp)
  target_link_libraries(tilth-bench-${name} PRIVATE tilth::tilth tilth_project_flags CLI11::CLI11)
endforeach()
