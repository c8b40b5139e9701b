# The missions module (missions/) through the command line as a user runs it: `tubewalk mission`,
# `tubewalk montecarlo` and the horizon study on the example missions (labels missions, examples).
if(NOT TARGET tubewalk_cli)
  return()
endif()
set(_tw $<TARGET_FILE:tubewalk_cli>)
set(_expect ${PROJECT_SOURCE_DIR}/tests/integration/expect_exit.sh)
set(_ex ${PROJECT_SOURCE_DIR}/examples)
set(_out ${PROJECT_BINARY_DIR}/examples-out)   # shared with examples/ (the three-node design)
file(MAKE_DIRECTORY ${_out})

function(tubewalk_mission_test name code)
  add_test(NAME missions.${name} COMMAND bash ${_expect} ${code} ${ARGN})
  set_tests_properties(missions.${name} PROPERTIES LABELS "missions;examples;quick" TIMEOUT 600)
endfunction()

# The paper's mission on its tube problem (crazyflie_forward_tube.yaml, docs/results.md): every
# link proved (plant-corrected polytope, decision 106), certified end to end.
tubewalk_mission_test(mission_crazyflie_forward_certified 0 --grep "certified yes" --grep "violations 0 state / 0 input, tube exits 0"
                      --grep "QP usable ([0-9]+)/\\1," --file ${_out}/forward_certified/summary.json --
                      ${_tw} mission ${_ex}/missions/crazyflie_forward.yaml --out ${_out}/forward_certified --no-plots)
# The whole pipeline without sets (untightened constraints, reported as not certified).
foreach(m crazyflie_forward obstacle)
  tubewalk_mission_test(mission_${m}_fly 0 --grep "certified no" --grep "violations 0 state" --file ${_out}/${m}/summary.json
                        -- ${_tw} mission ${_ex}/missions/${m}.yaml --out ${_out}/${m} --no-sets --extra-samples 5)
endforeach()
# The 16-cell mission: its walk switches between cells 7 and 8 (hover is their boundary).
tubewalk_mission_test(mission_crazyflie_16cells_fly 0 --grep "certified no" --grep "violations 0 state"
                      --grep "QP usable ([0-9]+)/\\1," --file ${_out}/crazyflie_16cells/summary.json
                      -- ${_tw} mission ${_ex}/missions/crazyflie_16cells.yaml --out ${_out}/crazyflie_16cells --no-sets
                      --extra-samples 5 --no-plots)
# Switched stage weights (docs/decisions.md 41): phases and the ramp in the report and weights.csv.
tubewalk_mission_test(mission_crazyflie_switched_weights_fly 0 --grep "certified no" --grep "violations 0 state"
                      --grep "QP usable ([0-9]+)/\\1," --grep "2 stage-weight phases"
                      --file ${_out}/crazyflie_switched_weights/weights.csv
                      -- ${_tw} mission ${_ex}/missions/crazyflie_switched_weights.yaml
                      --out ${_out}/crazyflie_switched_weights --no-sets --extra-samples 5 --no-plots)
tubewalk_mission_test(montecarlo_forward 0 --grep "state constraint violations 0" --grep "input constraint violations 0"
                      --grep "tube exits 0" --grep "unusable QPs 0" --file ${_out}/mc/montecarlo.json --
                      ${_tw} montecarlo ${_ex}/missions/crazyflie_forward.yaml --runs 8 --out ${_out}/mc
                      --extra-samples 5 --no-plots)
# Goal changes in flight (issue 18): the online planner beside the loop in wall time, reusing the
# forward mission's design (same problem). Whether a plan beats its wall deadline depends on the
# machine's load, so only what holds either way is checked (no violations; every event reported);
# adoption, delays and missed deadlines are in summary.json / montecarlo.json (label slow).
set_tests_properties(missions.mission_crazyflie_forward_certified PROPERTIES FIXTURES_SETUP forward_mission_design)
tubewalk_mission_test(mission_crazyflie_forward_goal_changes_fly 0 --grep "violations 0 state / 0 input, tube exits 0"
                      --grep "goal [(]0.6, 0[)] at 4 s: " --grep "goal [(]0.9, 0[)] at 12 s: "
                      --file ${_out}/forward_goal_changes/summary.json --
                      ${_tw} mission ${_ex}/missions/crazyflie_forward_goal_changes.yaml
                      --design ${_out}/forward_certified/design.json --out ${_out}/forward_goal_changes --no-plots)
tubewalk_mission_test(montecarlo_forward_moving_goal 0 --grep "state constraint violations 0"
                      --grep "input constraint violations 0" --grep "tube exits 0" --grep "replanning: 25 goal events"
                      --file ${_out}/mc_moving_goal/montecarlo.json --
                      ${_tw} montecarlo ${_ex}/missions/crazyflie_forward_moving_goal.yaml --runs 5 --threads 1
                      --design ${_out}/forward_certified/design.json --out ${_out}/mc_moving_goal --no-plots)
foreach(t mission_crazyflie_forward_goal_changes_fly montecarlo_forward_moving_goal)
  set_tests_properties(missions.${t} PROPERTIES FIXTURES_REQUIRED forward_mission_design LABELS "missions;examples;slow")
endforeach()

# Horizon study (examples/studies/horizon.yaml, `type: horizon`).
tubewalk_mission_test(study_horizon 0 --grep "\\| 10 \\| LMI P_i \\|" --file ${_out}/study_horizon/horizon.csv --
                      ${_tw} study ${_ex}/studies/horizon.yaml --out ${_out}/study_horizon --quick --quiet)
# The same study without tube sets (untightened constraints, said in the table header).
tubewalk_mission_test(study_horizon_no_sets 0 --grep "Without tube sets" --grep "\\| 10 \\| LMI P_i \\|"
                      --file ${_out}/study_horizon_no_sets/horizon.csv --
                      ${_tw} study ${_ex}/studies/horizon.yaml --out ${_out}/study_horizon_no_sets --quick --quiet --no-sets)

# The three-node forward flight on the design of example.problem_forward_3nodes_design (fixture
# forward_3nodes_design, examples/CMakeLists.txt): walk 0 1 0 63 0, 0 violations, 0 tube exits.
tubewalk_mission_test(mission_crazyflie_forward_3nodes_certified 0 --grep "certified no \\(weakest link: W: discretisation-error change"
                      --grep "violations 0 state / 0 input, tube exits 0" --grep "QP usable ([0-9]+)/\\1,"
                      --file ${_out}/forward_3nodes/report.md --
                      ${_tw} mission ${_ex}/missions/crazyflie_forward_3nodes.yaml --design ${_out}/forward_3nodes_design.json
                      --out ${_out}/forward_3nodes --no-plots)
tubewalk_mission_test(mission_crazyflie_forward_3nodes_walk 0 --grep "walk: 0 1 0 63 0" --
                      grep "walk:" ${_out}/forward_3nodes/report.md)
set_tests_properties(missions.mission_crazyflie_forward_3nodes_certified PROPERTIES
                     FIXTURES_REQUIRED forward_3nodes_design FIXTURES_SETUP forward_3nodes_flight)
set_tests_properties(missions.mission_crazyflie_forward_3nodes_walk PROPERTIES FIXTURES_REQUIRED forward_3nodes_flight)
tubewalk_mission_test(montecarlo_forward_3nodes 0 --grep "state constraint violations 0" --grep "input constraint violations 0"
                      --grep "tube exits 0" --grep "unusable QPs 0" --file ${_out}/mc_3nodes/montecarlo.json --
                      ${_tw} montecarlo ${_ex}/missions/crazyflie_forward_3nodes.yaml --runs 8
                      --design ${_out}/forward_3nodes_design.json --out ${_out}/mc_3nodes --no-plots)
set_tests_properties(missions.montecarlo_forward_3nodes PROPERTIES FIXTURES_REQUIRED forward_3nodes_design)
