file(GLOB SP_APPEARANCE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_appearance STATIC ${SP_APPEARANCE_SRC})
target_include_directories(sp_appearance PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_appearance PUBLIC sp_base PRIVATE Threads::Threads)
