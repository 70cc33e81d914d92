function(tilth_program name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE tilth::tilth tilth_project_flags CLI11::CLI11 nlohmann_json::nlohmann_json)
  install(TARGETS ${name})
endfunction()

tilth_program(tilth-impact impact/main.cpp)
tilth_program(tilth-settle settle/main.cpp)
tilth_program(tilth-doe doe/main.cpp)
