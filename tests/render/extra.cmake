# Exit code 77 is a skip (printed with the reason): render.test_env's MIS case needs Blender's
# HDRIs (SP_BLENDER_HDRI_DIR, package blender-data). Never a silent pass.
foreach(t render.test_env)
  if(TEST ${t})
    set_tests_properties(${t} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
endforeach()
