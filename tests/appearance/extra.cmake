# tests/appearance/extra.cmake: test_surface needs the model file and skips (exit 77) without it.
set_tests_properties(appearance.test_surface PROPERTIES SKIP_RETURN_CODE 77)
