# The binary these tests run reads truncated PNGs on purpose (view of a damaged dataset), which
# hits OpenImageIO 2.4's small leak in its PNG error path (tests/img/lsan.supp names exactly that
# frame): suppress it for the processes these tests start, nothing else.
foreach(t gen.test_view gen.test_faults gen.test_cli_input gen.test_dataset gen.test_exports)
  if(TEST ${t})
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0"
      "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/img/lsan.supp:print_suppressions=0")
  endif()
endforeach()
# gen.test_faults exits 77 (skipped, with the reason printed) when a case needs root (tmpfs,
# PID namespaces) or strace cannot trace; never a silent pass.
if(TEST gen.test_faults)
  set_tests_properties(gen.test_faults PROPERTIES SKIP_RETURN_CODE 77)
endif()
# gen.install: cmake --install into a temporary prefix, then the installed binary outside the
# checkout (tests/gen/test_install.sh). Skips (77) without the fixture's model file.
add_test(NAME gen.install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gen/test_install.sh ${CMAKE_BINARY_DIR}
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(gen.install PROPERTIES LABELS gen ENVIRONMENT "${SPHEAR_TEST_ENV}"
  FIXTURES_REQUIRED sphear_model SKIP_RETURN_CODE 77)
