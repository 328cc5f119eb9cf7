# tests/: one folder per area (toml, recipe, model, render, img, hair, appearance, gen).
# Every tests/<area>/test_*.c becomes a ctest test named <area>.<name>, linked against the
# libraries of its area only (SP_TEST_LIBS_<area> below), run from the build directory with these environment variables:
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
  "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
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
      set_tests_properties(${area}.${name} PROPERTIES ENVIRONMENT "${SPHEAR_TEST_ENV}" LABELS ${area})
      if(area IN_LIST SP_TEST_NEEDS_MODEL)
        set_tests_properties(${area}.${name} PROPERTIES FIXTURES_REQUIRED sphear_model)
      endif()
    endforeach()
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/extra.cmake)
      include(${CMAKE_CURRENT_SOURCE_DIR}/${area}/extra.cmake)
    endif()
  endif()
endforeach()
