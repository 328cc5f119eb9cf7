# img tests read truncated PNGs on purpose, which hits a small leak inside OpenImageIO 2.4
# (see lsan.supp): suppress exactly that frame for these tests.
foreach(t img.test_img img.test_encode)
  if(TEST ${t})
    # full malloc stacks, so the suppression can see OIIO's frame (the default fast unwinder
    # stops inside libstdc++)
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0"
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/img/lsan.supp:print_suppressions=0")
  endif()
endforeach()

# Exit code 77 is a skip (printed with the reason): the Blender HDRIs are missing, or the
# full-disk cases cannot mount a tmpfs (not root). Never a silent pass.
foreach(t img.test_img img.test_exr img.test_write_faults)
  if(TEST ${t})
    set_tests_properties(${t} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endforeach()
