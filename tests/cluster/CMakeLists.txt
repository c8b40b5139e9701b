# Studies across machines (issue 17): shards merged byte for byte, and the Slurm job-array path
# on a one-node cluster that the test starts as root on loopback (label `cluster`; skipped with
# exit 77 when not root or Slurm/munge are missing).
set(_tw $<TARGET_FILE:tubewalk_cli>)
set(_study ${PROJECT_SOURCE_DIR}/examples/studies/cells_vs_pitch_error.yaml)
add_test(NAME study.shards_merge
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_shards.sh ${_tw} ${_study} ${CMAKE_CURRENT_BINARY_DIR}/shards 4)
set_tests_properties(study.shards_merge PROPERTIES LABELS "design;cluster" TIMEOUT 600)
add_test(NAME cluster.slurm_study
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_study.sh ${_tw} ${_study} ${CMAKE_CURRENT_BINARY_DIR}/slurm)
set_tests_properties(cluster.slurm_study PROPERTIES LABELS "cluster" TIMEOUT 900 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
