# tests/scene/extra.cmake: scene tests skip (exit 77) when the model file or the binary is missing.
set_tests_properties(scene.test_scene scene.test_cli scene.test_render PROPERTIES SKIP_RETURN_CODE 77)
