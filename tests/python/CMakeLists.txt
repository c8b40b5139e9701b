# The Python module (python/, docs/python.md) under pytest, one ctest entry per test file (label
# python). pytest's own exit codes fail the test, including 5 (no tests collected).
if(NOT TARGET tubewalk_python)
  return()
endif()
set(_files test_problem_design.py test_plan_simulate.py test_missions.py test_install.py test_examples.py)
foreach(f ${_files})
  get_filename_component(name ${f} NAME_WE)
  add_test(NAME python.${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${f}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.${name} PROPERTIES LABELS "python;quick" TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;TUBEWALK_CLI=$<TARGET_FILE:tubewalk_cli>;TUBEWALK_SOURCE_DIR=${PROJECT_SOURCE_DIR};TUBEWALK_BUILD_DIR=${PROJECT_BINARY_DIR};TUBEWALK_PYTHON=${Python3_EXECUTABLE};TUBEWALK_PYTHON_INSTALL_DIR=${TUBEWALK_PYTHON_INSTALL_DIR};TUBEWALK_CMAKE=${CMAKE_COMMAND}")
endforeach()

# The independent re-check (scripts/recheck.py, decision 186): numpy for the model, its RK4 plant
# and Jacobians, HiGHS (SciPy) for every LP, on the shipped 8-cell envelope design (sampled LPs:
# about 6 s), and its self-test: with W scaled by 0.8 the W check must fail (exit 1). The full
# re-checks of every shipped certified design are in docs/results.md (minutes each).
set(_recheck_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1")
# recheck.NAME: scripts/recheck.py on examples/problems/PROBLEM.yaml with 2 000 sampled LPs per
# set check, 10^5 W samples and HULL polytope points per node; NODE is a node whose W and hull
# lines must say 0 outside.
function(tubewalk_recheck_test name problem node hull)
  add_test(NAME recheck.${name}
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/expect_exit.sh 0 --grep "RE-CHECK HOLDS"
                   --grep "holds  node ${node}: W bounds the RK4 plant's one-step error: 100000 samples, 0 outside"
                   --grep "holds  node ${node}: prediction Jacobians in the polytope: ${hull} reference points, 0 outside"
                   --grep "holds  Z_x: " --grep "holds  X_f: Phi X_f"
                   -- ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/recheck.py
                   ${PROJECT_SOURCE_DIR}/examples/problems/${problem}.yaml --lp-sample 2000
                   --samples 100000 --hull-samples ${hull})
  set_tests_properties(recheck.${name} PROPERTIES LABELS "python;recheck;quick" TIMEOUT 300 ENVIRONMENT "${_recheck_env}")
endfunction()
tubewalk_recheck_test(crazyflie_8cells_envelope crazyflie_8cells_envelope 0 300)
# The main job's design (the 32-cell ring, nodes {31, 0, 1}): about 13 s.
tubewalk_recheck_test(crazyflie_forward_32cells crazyflie_forward_32cells 1 200)
add_test(NAME recheck.self_test_fails_with_a_smaller_w
         COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/expect_exit.sh 1 --grep "RE-CHECK FAILS"
                 --grep "FAILS  node 0: W bounds the RK4 plant's one-step error"
                 -- ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/recheck.py
                 ${PROJECT_SOURCE_DIR}/examples/problems/crazyflie_8cells_envelope.yaml --lp-sample 200
                 --samples 20000 --hull-samples 20 --scale-w 0.8)
set_tests_properties(recheck.self_test_fails_with_a_smaller_w PROPERTIES
                     LABELS "python;recheck;quick" TIMEOUT 300 ENVIRONMENT "${_recheck_env}")
