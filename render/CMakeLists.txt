# render/: the Embree path tracer, environment light, materials, AOVs, image/colour I/O.
# C, except the thin C++ shim over OpenImageIO/OpenColorIO behind an extern "C" header.
file(GLOB SP_RENDER_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sp_render STATIC ${SP_RENDER_SRC})
target_include_directories(sp_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_render PUBLIC sp_base embree PkgConfig::OIIO PkgConfig::OCIO
  PkgConfig::OPENEXR Threads::Threads)
