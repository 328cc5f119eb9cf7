# gen/scene/: the one way from a head (geometry, appearance maps, hair strands) to a render
# scene, its materials, its camera and its lighting. Every command, test and bench that renders
# a head goes through here, so a preview and a dataset image of the same parameters match.
file(GLOB SP_SCENE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_scene STATIC ${SP_SCENE_SRC})
target_include_directories(sp_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_scene PUBLIC sp_head sp_hair sp_appearance sp_render sp_base PRIVATE sp_image)
