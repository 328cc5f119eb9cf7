# base/: errors, files, random numbers, maths, colour temperature, labels, JSON writer, progress line. Depends on nothing
# of the project; every other library may use it.
add_library(sp_base STATIC sp_err.c sp_rng.c sp_file.c sp_paths.c sp_cct.c jw.c progress.c)
target_include_directories(sp_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_base PUBLIC ZLIB::ZLIB m Threads::Threads)
