# tests/hair/extra.cmake: hair tests skip (exit 77) when the model file is missing.
set_tests_properties(hair.test_nonfinite PROPERTIES SKIP_RETURN_CODE 77)
