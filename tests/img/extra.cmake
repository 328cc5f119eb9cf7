# img tests read truncated PNGs on purpose, which hits a small leak inside OpenImageIO 2.4
# (see lsan.supp): suppress exactly that frame for these tests.
foreach(t img.test_img)
  if(TEST ${t})
    # full malloc stacks, so the suppression can see OIIO's frame (the default fast unwinder
    # stops inside libstdc++)
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT
      "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0"
      "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/img/lsan.supp:print_suppressions=0")
  endif()
endforeach()
