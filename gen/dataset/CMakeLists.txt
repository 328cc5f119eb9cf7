file(GLOB SP_DATASET_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_dataset STATIC ${SP_DATASET_SRC})
target_include_directories(sp_dataset PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_dataset PUBLIC sp_pipeline sp_recipe sp_base PRIVATE sp_image PkgConfig::CJSON)
# the HTML viewer page, embedded into the binary as vw_page (gen/dataset/viewer.c)
add_custom_command(OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.c
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/viewer/index.html
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer_page.c -DNAME=vw_page -P ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/viewer/index.html ${CMAKE_CURRENT_SOURCE_DIR}/viewer/embed.cmake)
target_sources(sp_dataset PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/viewer_page.c)
