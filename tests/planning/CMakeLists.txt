tubewalk_add_test(tubewalk_planning_tests
  SOURCES test_trajectory_optimizer.cpp test_kinodynamic.cpp test_missions.cpp
  LIBS tubewalk::planning
  LABELS "planning;quick")

# The command line: exit code 3 and a clear status for unreachable goals, within the budget.
if(TARGET tubewalk_cli)
  foreach(case goal_in_obstacle behind_wall)
    add_test(NAME planning.cli_exit3_${case}
             COMMAND sh -c "'$<TARGET_FILE:tubewalk_cli>' plan '${CMAKE_CURRENT_SOURCE_DIR}/data/${case}.yaml' -o '${CMAKE_CURRENT_BINARY_DIR}/${case}.csv'; test $? -eq 3")
    set_tests_properties(planning.cli_exit3_${case} PROPERTIES LABELS "planning;quick;asan-cli" TIMEOUT 120)
  endforeach()
  add_test(NAME planning.cli_forward
           COMMAND tubewalk_cli plan ${PROJECT_SOURCE_DIR}/examples/missions/crazyflie_forward.yaml
                   -o ${CMAKE_CURRENT_BINARY_DIR}/forward_ref.csv)
  set_tests_properties(planning.cli_forward PROPERTIES LABELS "planning;quick" TIMEOUT 60)
endif()
tubewalk_add_test(tubewalk_any_model_tests
  SOURCES test_any_model.cpp
  LIBS tubewalk::planning tubewalk::design tubewalk::runtime
  LABELS "planning;quick;models")
# Online replanning beside the loop (issue 18): planner thread, wall-time loop, late adoption.
tubewalk_add_test(tubewalk_online_replanning_tests
  SOURCES test_online_replanning.cpp
  LIBS tubewalk::planning tubewalk::runtime
  LABELS "planning;slow;replan")
target_include_directories(tubewalk_online_replanning_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)

# An infeasible plan names the bounds that rule it out, with the option that moves each (issue 16).
if(TARGET tubewalk_cli)
  add_test(NAME planning.cli_infeasible_names_bounds
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/expect_exit.sh 3
                   --grep "state v_f at its upper bound 0.06 on [0-9]+/[0-9]+ samples"
                   --grep "moved by mission state_bounds.v_f" --grep "final time 3 s at its maximum \\(moved by mission duration.max"
                   -- $<TARGET_FILE:tubewalk_cli> plan ${CMAKE_CURRENT_SOURCE_DIR}/data/too_short.yaml
                   -o ${CMAKE_CURRENT_BINARY_DIR}/too_short.csv)
  set_tests_properties(planning.cli_infeasible_names_bounds PROPERTIES LABELS "planning;quick;asan-cli" TIMEOUT 120)
endif()

# A moving goal with billions of steps is refused by the reader, with its line (decision 147).
if(TARGET tubewalk_cli)
  add_test(NAME planning.moving_goal_step_count_bounded
           COMMAND bash ${PROJECT_SOURCE_DIR}/tests/integration/expect_exit.sh 2
                   --grep "moving_goal_billions.yaml:10: moving_goal.every: 2.0: gives 2.14748e[+]09 goal steps from 3 s to 4.29497e[+]09 s: at most 10000"
                   -- $<TARGET_FILE:tubewalk_cli> check --kind mission ${CMAKE_CURRENT_SOURCE_DIR}/data/moving_goal_billions.yaml)
  set_tests_properties(planning.moving_goal_step_count_bounded PROPERTIES LABELS "planning;quick;asan-cli" TIMEOUT 60)
endif()
