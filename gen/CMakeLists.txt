# gen/: TOML, recipes, sampling, scheduling, dataset writers and the sphear-gen CLI.
file(GLOB SP_GEN_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
list(REMOVE_ITEM SP_GEN_SRC ${CMAKE_CURRENT_SOURCE_DIR}/main.c)
add_library(sp_gen STATIC ${SP_GEN_SRC})
target_include_directories(sp_gen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_gen PUBLIC sp_model sp_render sp_base PkgConfig::CJSON)
add_executable(sphear-gen main.c)
target_link_libraries(sphear-gen PRIVATE sp_gen)
set_target_properties(sphear-gen PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
