# tests/: one folder per area (toml, recipe, model, render, img, hair, appearance, gen).
# Every tests/<area>/test_*.c becomes a ctest test named <area>.<name>, linked against the
# libraries of its area only (SP_TEST_LIBS_<area> below), run from the build directory with these
# environment variables (a test never falls back to a compiled-in path: without them it skips, 77):
#   SPHEAR_SOURCE_DIR  the checkout,   SPHEAR_BIN  the sphear-gen binary,
#   SPHEAR_ASSETS      where set-up put generated assets,
#   SPHEAR_MODEL       the model file the fixture test model.build writes for this build.
# Tests of the areas that need a head (SP_TEST_NEEDS_MODEL) require the fixture sphear_model (set
# up by tests/model/extra.cmake), so they run after the model file is built; toml, recipe, img
# and render tests need no model.
# An area may add tests/<area>/extra.cmake for tests that need more (fixtures, scripts).
set(SPHEAR_TEST_ENV
  "SPHEAR_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
  "SPHEAR_BIN=$<TARGET_FILE:sphear-gen>"
  "SPHEAR_ASSETS=${CMAKE_SOURCE_DIR}/assets"
  "SPHEAR_MODEL=${CMAKE_BINARY_DIR}/assets/sphear-head.safetensors"
  "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1"
  "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1"
  "TSAN_OPTIONS=halt_on_error=1:exitcode=66:second_deadlock_stack=1:suppressions=${CMAKE_SOURCE_DIR}/tests/tsan.supp")
set(SP_TEST_LIBS_toml sp_toml sp_recipe)
set(SP_TEST_LIBS_recipe sp_recipe)
set(SP_TEST_LIBS_img sp_image)
set(SP_TEST_LIBS_render sp_render sp_image)
set(SP_TEST_LIBS_model sp_head)
set(SP_TEST_LIBS_hair sp_hair sp_head)
set(SP_TEST_LIBS_appearance sp_appearance sp_scene sp_head sp_render sp_image)
set(SP_TEST_LIBS_gen sp_dataset sp_pipeline sp_recipe sp_image PkgConfig::CJSON)
set(SP_TEST_LIBS_scene sp_scene sp_appearance sp_hair sp_head sp_render sp_image)
set(SP_TEST_NEEDS_MODEL model hair appearance gen scene)
file(GLOB SP_TEST_AREAS LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(area ${SP_TEST_AREAS})
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${area})
    file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/test_*.c)
    foreach(src ${tests})
      get_filename_component(name ${src} NAME_WE)
      set(exe ${area}_${name})
      add_executable(${exe} ${src})
      if(NOT DEFINED SP_TEST_LIBS_${area})
        message(FATAL_ERROR "tests/${area}: add SP_TEST_LIBS_${area} to tests/CMakeLists.txt")
      endif()
      target_link_libraries(${exe} PRIVATE ${SP_TEST_LIBS_${area}} sp_base)
      target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/common)
      add_test(NAME ${area}.${name} COMMAND ${exe} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
      # 77: skipped (an input is missing, e.g. run outside ctest without these variables)
      set_tests_properties(${area}.${name} PROPERTIES ENVIRONMENT "${SPHEAR_TEST_ENV}" LABELS ${area}
        SKIP_RETURN_CODE 77)
      if(area IN_LIST SP_TEST_NEEDS_MODEL)
        set_tests_properties(${area}.${name} PROPERTIES FIXTURES_REQUIRED sphear_model)
      endif()
    endforeach()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/extra.cmake)
      include(${CMAKE_CURRENT_SOURCE_DIR}/${area}/extra.cmake)
    endif()
  endif()
endforeach()

# ThreadSanitizer (tools/test.sh: build-tsan, -DSPHEAR_TSAN=ON): the tests that run our threads
# (the render pool's tiles, appearance map threads, hair builders, OpenColorIO from threads, whole
# runs of the binary) carry the label tsan; `ninja tsan-tests` builds just them. TSAN_OPTIONS
# (SPHEAR_TEST_ENV): any report fails the process (exit 66 of a child binary fails its test).
# tests/tsan.supp names only races inside Embree, TBB and OpenImageIO/OpenColorIO/OpenEXR, which
# are not instrumented; never one of ours.
set(SP_TSAN_TESTS render.test_determinism render.test_golden img.test_color appearance.test_maps
  appearance.test_render hair.test_gen hair.test_hm gen.test_landmarks gen.test_sample gen.test_stale)
set(SP_TSAN_TARGETS sphear-gen)
foreach(t ${SP_TSAN_TESTS})
  if(TEST ${t})
    set_property(TEST ${t} APPEND PROPERTY LABELS tsan)
    string(REPLACE "." "_" exe ${t})
    list(APPEND SP_TSAN_TARGETS ${exe})
  endif()
endforeach()
add_custom_target(tsan-tests DEPENDS ${SP_TSAN_TARGETS})
