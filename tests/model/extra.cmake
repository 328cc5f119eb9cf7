# model.build: builds the default model file from ICT-FaceKit + the FaceMesh npm package into
# the build directory. Every model/render/gen test requires its fixture (sphear_model).
add_test(NAME model.build
  COMMAND $<TARGET_FILE:sphear-gen> model build -o ${CMAKE_BINARY_DIR}/assets/sphear-head.safetensors
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(model.build PROPERTIES FIXTURES_SETUP sphear_model LABELS model
  ENVIRONMENT "${SPHEAR_TEST_ENV}")

# model.fetch_ict: the ICT download script against a local file:// mirror (no network needed).
add_test(NAME model.fetch_ict
  COMMAND bash ${CMAKE_SOURCE_DIR}/tests/model/test_fetch_ict.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test_fetch_ict)
set_tests_properties(model.fetch_ict PROPERTIES LABELS model ENVIRONMENT "${SPHEAR_TEST_ENV}" SKIP_RETURN_CODE 77)

# Tests exit 77 (skipped) when an environment variable ctest sets (SPHEAR_MODEL, SPHEAR_BIN,
# SPHEAR_SOURCE_DIR) is missing, test_corrupt also when the model file is missing, test_sources
# when no ICT-FaceKit sources are found.
set_tests_properties(model.test_corrupt model.test_export model.test_landmarks model.test_load model.test_sources model.test_lmtable
  PROPERTIES SKIP_RETURN_CODE 77)

# fuzz_model: libFuzzer target for the model-file loader (only with -DSPHEAR_FUZZ=ON and clang;
# tests/toml/extra.cmake checks the compiler). The loader's sources are compiled into the target
# so they carry the coverage instrumentation and the sanitizers. model.fuzz_replay runs the
# seeds and the kept crashers once (not a fuzzing run).
if(SPHEAR_FUZZ)
  add_executable(fuzz_model ${CMAKE_CURRENT_SOURCE_DIR}/model/fuzz_model.c
    ${CMAKE_SOURCE_DIR}/model/head/hm_model.c ${CMAKE_SOURCE_DIR}/model/head/hm_st.c ${CMAKE_SOURCE_DIR}/model/head/hm_expr.c
    ${CMAKE_SOURCE_DIR}/base/sp_err.c ${CMAKE_SOURCE_DIR}/base/sp_file.c ${CMAKE_SOURCE_DIR}/base/sp_rng.c)
  target_include_directories(fuzz_model PRIVATE ${CMAKE_SOURCE_DIR}/model/head ${CMAKE_SOURCE_DIR}/base)
  target_compile_options(fuzz_model PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1)
  target_link_options(fuzz_model PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(fuzz_model PRIVATE PkgConfig::CJSON ZLIB::ZLIB m)
  add_test(NAME model.fuzz_replay COMMAND fuzz_model -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/model/fuzz_seed
    ${CMAKE_CURRENT_SOURCE_DIR}/model/fuzz_regress)
  set_tests_properties(model.fuzz_replay PROPERTIES LABELS model)
endif()
