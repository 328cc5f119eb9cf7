# python.reader: the sphear_data package (python/) against datasets the real binary makes, run
# by pytest with Debian's /usr/bin/python3 (numpy, Pillow, torch, OpenImageIO, pytest: see
# tools/install-deps.sh). A missing interpreter, pytest or module fails the test; nothing skips.
find_program(SPHEAR_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT SPHEAR_PYTHON)
  find_program(SPHEAR_PYTHON NAMES python3)
endif()
if(SPHEAR_PYTHON)
  add_test(NAME python.reader
    COMMAND ${SPHEAR_PYTHON} -m pytest -q -p no:cacheprovider -o addopts=
            --basetemp=${CMAKE_BINARY_DIR}/test_python ${CMAKE_CURRENT_SOURCE_DIR}/python
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
else()
  message(WARNING "python3 not found: the test python.reader will fail (run tools/install-deps.sh)")
  add_test(NAME python.reader COMMAND ${CMAKE_COMMAND} -E false)
endif()
set_tests_properties(python.reader PROPERTIES FIXTURES_REQUIRED sphear_model LABELS python
  ENVIRONMENT "${SPHEAR_TEST_ENV}" TIMEOUT 2400)
