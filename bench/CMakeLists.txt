# bench/: speed and memory figures. Every bench/bench_*.c becomes an executable (not a test:
# no timing asserts anywhere). Run them from the build directory; they print figures and ratios.
file(GLOB SP_BENCH_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src ${SP_BENCH_SRC})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sp_dataset sp_pipeline sp_scene sp_image sp_render sp_hair sp_appearance sp_head sp_base)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
endforeach()
