# The four bench programs' code is bench/programs.cpp, compiled once in the programs' library
# (tilth_program_code, top-level CMakeLists.txt); each program is a one-line main.
foreach(name settle dense bonded clumps)
  tilth_add_program(tilth-bench-${name} ${name}.cpp)
endforeach()
