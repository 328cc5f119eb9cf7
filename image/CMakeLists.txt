# image/: image files and display colour (OpenImageIO, OpenColorIO through a thin C++ shim) and
# multi-channel EXR (OpenEXR core). Knows nothing of rendering or heads.
add_library(sp_image STATIC img_oiio.cpp exr.c img_sensor.c)
target_include_directories(sp_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_image PUBLIC sp_base PRIVATE PkgConfig::OIIO PkgConfig::OCIO PkgConfig::OPENEXR)
