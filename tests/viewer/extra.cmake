# viewer.browser: the HTML viewer in headless Debian Chromium through npm playwright-core
# (tests/viewer/test_browser.js). Skips (77) only outside ctest; a missing node, chromium or playwright-core fails,
# since tools/install-deps.sh installs all three. NODE_PATH from the caller's environment is
# searched after the checkout's node_modules.
find_program(SPHEAR_NODE node)
if(NOT SPHEAR_NODE)
  set(SPHEAR_NODE node) # not found: the test fails when run, naming it
endif()
add_test(NAME viewer.browser
  COMMAND ${SPHEAR_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/viewer/test_browser.js
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(viewer.browser PROPERTIES
  ENVIRONMENT "${SPHEAR_TEST_ENV};VW_OUT=${CMAKE_BINARY_DIR}/test_viewer"
  FIXTURES_REQUIRED sphear_model LABELS viewer TIMEOUT 600 SKIP_RETURN_CODE 77)
