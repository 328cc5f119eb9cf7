# gen/: TOML, recipes, sampling, scheduling, dataset writers and the sphear-gen CLI.
file(GLOB SP_GEN_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM SP_GEN_SRC ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
add_library(sp_gen STATIC ${SP_GEN_SRC})
target_include_directories(sp_gen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_gen PUBLIC sp_model sp_render sp_base PkgConfig::CJSON)
add_executable(sphear-gen main.c)
target_link_libraries(sphear-gen PRIVATE sp_gen)
set_target_properties(sphear-gen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# the HTML viewer page, embedded into the binary as vw_page (gen/viewer.c)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.c
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/viewer/index.html
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_page.c -DNAME=vw_page -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/index.html ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed.cmake)
target_sources(sp_gen PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.c)
