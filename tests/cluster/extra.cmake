# tests/cluster: a real single-node Slurm (tests/cluster/slurm_env.sh) runs a dataset as an
# array job. The test exits 77 (skipped, the reason printed) only when the Slurm daemons cannot
# start (not installed, not root); CI installs slurm-wlm and munge and runs as root.
add_test(NAME cluster.slurm_array
  COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/test_slurm_array.sh
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(cluster.slurm_array PROPERTIES ENVIRONMENT "${SPHEAR_TEST_ENV}"
  LABELS cluster SKIP_RETURN_CODE 77 TIMEOUT 600 FIXTURES_REQUIRED sphear_model)
