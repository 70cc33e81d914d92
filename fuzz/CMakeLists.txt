# libFuzzer harnesses for the parsers (the "fuzz" preset; clang only, never in the default
# build): fuzz-csv (csv_table), fuzz-stl (ASCII and binary STL), fuzz-clump-template,
# fuzz-checkpoint (simulation checkpoints; fuzz-checkpoint-seed writes its seeds),
# fuzz-stored-result (the programs' run caches, study/stored_result.hpp). Seed
# corpora in corpus/<name>. Run one for ten minutes:
#   build/fuzz/fuzz/fuzz-stl -max_total_time=600 -max_len=4096 fuzz/corpus/stl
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
