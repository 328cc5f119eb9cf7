# render/: the Embree path tracer: scenes of meshes and curves, generic BSDFs, environment light,
# AOVs. Knows nothing of heads, images on disk or recipes.
file(GLOB SP_RENDER_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_render STATIC ${SP_RENDER_SRC})
target_include_directories(sp_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# embree is public only because rt_internal.h (used by white-box tests and the bench) includes it
target_link_libraries(sp_render PUBLIC sp_base embree Threads::Threads)
