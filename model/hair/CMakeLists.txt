file(GLOB SP_HAIR_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_hair STATIC ${SP_HAIR_SRC})
target_include_directories(sp_hair PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# hr_hm.h (the adapter from an evaluated head to hr_mesh) includes hm.h
target_link_libraries(sp_hair PUBLIC sp_base sp_head PRIVATE PkgConfig::CJSON Threads::Threads)
