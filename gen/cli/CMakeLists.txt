file(GLOB SP_CLI_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(sphear-gen ${SP_CLI_SRC})
target_link_libraries(sphear-gen PRIVATE sp_dataset sp_pipeline sp_recipe sp_toml sp_image sp_render
  sp_scene sp_hair sp_appearance sp_head sp_base)
set_target_properties(sphear-gen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
