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
set_tests_properties(model.fetch_ict PROPERTIES LABELS model ENVIRONMENT "${SPHEAR_TEST_ENV}")

# model.test_corrupt exits 77 (skipped) when the model file is missing.
set_tests_properties(model.test_corrupt PROPERTIES SKIP_RETURN_CODE 77)
