add_library(sp_recipe STATIC recipe.c recipe_schema.c sample.c)
target_include_directories(sp_recipe PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sp_recipe PUBLIC sp_base sp_head sp_appearance sp_hair PRIVATE sp_toml PkgConfig::CJSON)
