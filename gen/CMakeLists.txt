# gen/: from a recipe to a dataset, one library per stage, data flowing one way:
#   toml/      the TOML 1.0 parser
#   recipe/    recipe schema, validation, sampling of one sample's typed parameters
#   scene/     head geometry + appearance + hair -> render scene, materials, camera, light
#   pipeline/  one sample: evaluate the model, build the scene, render, project landmarks
#   dataset/   writers, records, manifests, exports, the viewer
#   cli/       the sphear-gen command line
add_subdirectory(toml)
add_subdirectory(recipe)
add_subdirectory(scene)
add_subdirectory(pipeline)
add_subdirectory(dataset)
add_subdirectory(cli)
