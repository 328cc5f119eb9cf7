file(GLOB SP_PIPELINE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_pipeline STATIC ${SP_PIPELINE_SRC})
target_include_directories(sp_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_pipeline PUBLIC sp_recipe sp_scene sp_head sp_hair sp_appearance sp_render sp_base
  PRIVATE sp_image)
