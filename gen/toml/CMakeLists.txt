add_library(sp_toml STATIC toml.c)
target_include_directories(sp_toml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_toml PUBLIC sp_base)
