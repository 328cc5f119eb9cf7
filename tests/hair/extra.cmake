# tests/hair/extra.cmake: hair tests skip (exit 77) when the model file or an environment variable
# ctest sets (SPHEAR_MODEL, SPHEAR_BIN) is missing.
set_tests_properties(hair.test_nonfinite hair.test_hm hair.test_cli PROPERTIES SKIP_RETURN_CODE 77)

# fuzz_hair: libFuzzer target for the .hair reader (only with -DSPHEAR_FUZZ=ON and clang), the
# reader's sources compiled in for instrumentation; hair.fuzz_replay runs seeds and crashers once.
if(SPHEAR_FUZZ)
  add_executable(fuzz_hair ${CMAKE_CURRENT_SOURCE_DIR}/hair/fuzz_hair.c
    ${CMAKE_SOURCE_DIR}/model/hair/hr_io.c ${CMAKE_SOURCE_DIR}/model/hair/hr_repr.c ${CMAKE_SOURCE_DIR}/model/hair/hr_scalp.c
    ${CMAKE_SOURCE_DIR}/base/sp_err.c ${CMAKE_SOURCE_DIR}/base/sp_file.c ${CMAKE_SOURCE_DIR}/base/sp_rng.c)
  target_include_directories(fuzz_hair PRIVATE ${CMAKE_SOURCE_DIR}/model/hair ${CMAKE_SOURCE_DIR}/base)
  target_compile_options(fuzz_hair PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1)
  target_link_options(fuzz_hair PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_hair PRIVATE PkgConfig::CJSON ZLIB::ZLIB m)
  add_test(NAME hair.fuzz_replay COMMAND fuzz_hair -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/hair/fuzz_seed
    ${CMAKE_CURRENT_SOURCE_DIR}/hair/fuzz_regress)
  set_tests_properties(hair.fuzz_replay PROPERTIES LABELS hair)
endif()
