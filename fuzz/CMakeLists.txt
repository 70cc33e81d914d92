# libFuzzer harnesses for the parsers (the "fuzz" preset; clang only, never in the default
# build): fuzz-csv (csv_table), fuzz-stl (ASCII and binary STL), fuzz-clump-template,
# fuzz-checkpoint (simulation checkpoints; fuzz-checkpoint-seed writes its seeds),
# fuzz-stored-result (the programs' run caches, study/stored_result.hpp), fuzz-command-line
# (every program's options, below). Seed
# corpora in corpus/<name>. Run one for ten minutes:
#   build/fuzz/fuzz/fuzz-stl -max_total_time=600 -max_len=4096 fuzz/corpus/stl
# (fuzz-command-line: add -close_fd_mask=3, the programs' --help and refusals are many lines).
# (libFuzzer adds what it finds to the first corpus folder given; pass a scratch folder first to
# keep the repository's seeds as they are). A crash is kept as crash-<hash>; fix it and add the
# input to corpus/<name> so that the regression test replays it.
foreach(name csv stl clump_template checkpoint stored_result)
  string(REPLACE "_" "-" target fuzz-${name})
  add_executable(${target} fuzz_${name}.cpp)
  target_link_libraries(${target} PRIVATE tilth::study)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  # The seeds and every kept finding replayed once (no fuzzing): a regression test.
  add_test(NAME fuzz.${name}.corpus COMMAND ${target} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set_tests_properties(fuzz.${name}.corpus PROPERTIES LABELS fuzz)
endforeach()

find_package(nlohmann_json 3.9 REQUIRED)
target_link_libraries(fuzz-stored-result PRIVATE nlohmann_json::nlohmann_json)
add_executable(fuzz-checkpoint-seed fuzz_checkpoint_seed.cpp)
target_link_libraries(fuzz-checkpoint-seed PRIVATE tilth::tilth)

# Every program's command line (fuzz-command-line): the programs' code, instrumented with the
# rest (the fuzz preset builds the examples and benchmarks with -fsanitize=fuzzer-no-link).
if(TARGET tilth_program_code AND TILTH_BUILD_EXAMPLES AND TILTH_BUILD_BENCH)
  add_executable(fuzz-command-line fuzz_command_line.cpp)
  target_link_libraries(fuzz-command-line PRIVATE tilth_program_code)
  target_compile_options(fuzz-command-line PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1)
  target_link_options(fuzz-command-line PRIVATE -fsanitize=fuzzer,address,undefined)
  add_test(NAME fuzz.command_line.corpus COMMAND fuzz-command-line -runs=0 -close_fd_mask=3
           ${CMAKE_CURRENT_SOURCE_DIR}/corpus/command_line)
  set_tests_properties(fuzz.command_line.corpus PROPERTIES LABELS fuzz)
endif()
