# model/: the head model (import, model file, evaluation G, landmarks, appearance T, hair H).
# Knows nothing of Embree, datasets or recipes.
file(GLOB SP_MODEL_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_library(sp_model STATIC ${SP_MODEL_SRC})
target_include_directories(sp_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_model PUBLIC sp_base PkgConfig::CJSON Threads::Threads)
