# bench/: speed and memory figures. Every bench/bench_*.c becomes an executable (not a test:
# no timing asserts anywhere). Run them from the build directory; they print figures and ratios.
file(GLOB SP_BENCH_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.c)
foreach(src ${SP_BENCH_SRC})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE sp_dataset sp_pipeline sp_scene sp_image sp_render sp_hair sp_appearance sp_head sp_base)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
endforeach()
# bench_quality caches its converged references keyed by the sources that make the plain image
# (everything but the denoiser and the benches); CMake re-runs when one of them changes.
file(GLOB_RECURSE SP_QUALITY_SRC CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/base/*.[ch] ${CMAKE_SOURCE_DIR}/render/*.[ch]
     ${CMAKE_SOURCE_DIR}/model/*.[ch] ${CMAKE_SOURCE_DIR}/gen/*.[ch] ${CMAKE_SOURCE_DIR}/image/*.[ch]
     ${CMAKE_SOURCE_DIR}/image/*.cpp)
list(FILTER SP_QUALITY_SRC EXCLUDE REGEX "rt_denoise\\.[ch]$")
list(SORT SP_QUALITY_SRC)
set(SP_QUALITY_HASH_TEXT "")
foreach(f ${SP_QUALITY_SRC})
  file(SHA1 ${f} h)
  string(APPEND SP_QUALITY_HASH_TEXT "${h}")
endforeach()
string(SHA1 SP_QUALITY_HASH "${SP_QUALITY_HASH_TEXT}")
string(SUBSTRING ${SP_QUALITY_HASH} 0 12 SP_QUALITY_HASH)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SP_QUALITY_SRC})
target_compile_definitions(bench_quality PRIVATE BENCH_CODE_HASH="${SP_QUALITY_HASH}"
                           BENCH_CACHE_DIR="${CMAKE_BINARY_DIR}/bench-cache")
