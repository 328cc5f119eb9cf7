# tests/toml/extra.cmake: the libFuzzer target (only with -DSPHEAR_FUZZ=ON and clang).
# The parser, recipe and base sources are compiled straight into the target so that all of
# them carry the fuzzer's coverage instrumentation and the sanitizers.
if(SPHEAR_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPHEAR_FUZZ=ON needs clang: cmake -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ ...")
  endif()
  add_executable(fuzz_toml ${CMAKE_CURRENT_SOURCE_DIR}/toml/fuzz_toml.c
    ${CMAKE_SOURCE_DIR}/gen/toml/toml.c ${CMAKE_SOURCE_DIR}/gen/recipe/recipe.c ${CMAKE_SOURCE_DIR}/gen/recipe/recipe_schema.c
    ${CMAKE_SOURCE_DIR}/base/sp_err.c ${CMAKE_SOURCE_DIR}/base/sp_file.c ${CMAKE_SOURCE_DIR}/base/sp_rng.c)
  target_include_directories(fuzz_toml PRIVATE ${CMAKE_SOURCE_DIR}/gen/toml ${CMAKE_SOURCE_DIR}/gen/recipe ${CMAKE_SOURCE_DIR}/base)
  target_compile_options(fuzz_toml PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1)
  target_link_options(fuzz_toml PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_toml PRIVATE ZLIB::ZLIB m)
  # A short replay of the regression inputs through the fuzz build (not a fuzzing run).
  add_test(NAME toml.fuzz_replay COMMAND fuzz_toml -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/toml/regress)
  set_tests_properties(toml.fuzz_replay PROPERTIES LABELS toml)
endif()
