# The four bench programs' code is one translation unit (programs.cpp), compiled once into a
# static library; each program is a one-line main. Apart, the four took about 50 s each at -O3.
add_library(tilth_bench_programs STATIC programs.cpp)
target_link_libraries(tilth_bench_programs PUBLIC tilth_programs)
foreach(name settle dense bonded clumps)
  add_executable(tilth-bench-${name} ${name}.cpp)
  target_link_libraries(tilth-bench-${name} PRIVATE tilth_bench_programs)
endforeach()
