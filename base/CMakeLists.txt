add_library(sp_base STATIC sp_err.c sp_rng.c sp_file.c)
target_include_directories(sp_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_base PUBLIC ZLIB::ZLIB m)
