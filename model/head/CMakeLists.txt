file(GLOB SP_HEAD_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_head STATIC ${SP_HEAD_SRC})
target_include_directories(sp_head PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_head PUBLIC sp_base PRIVATE PkgConfig::CJSON Threads::Threads)
