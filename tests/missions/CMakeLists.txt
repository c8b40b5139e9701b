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
# Under ASan+UBSan in CI (scripts/asan-ci.sh full, decision 95): the whole pipeline once (LMI design
# without sets, Ipopt plan, flight, report, plots).
set_tests_properties(missions.mission_crazyflie_forward_fly PROPERTIES LABELS "missions;examples;quick;asan-cli")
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
tubewalk_mission_test(mission_crazyflie_forward_3nodes_certified 0 --grep "certified yes"
                      --grep "violations 0 state / 0 input, tube exits 0" --grep "QP usable ([0-9]+)/\\1,"
                      --file ${_out}/forward_3nodes/report.md --
                      ${_tw} mission ${_ex}/missions/crazyflie_forward_3nodes.yaml --design ${_out}/forward_3nodes_design.json
                      --out ${_out}/forward_3nodes --no-plots)
tubewalk_mission_test(mission_crazyflie_forward_3nodes_walk 0 --grep "walk: 0 \\([0-9]+ samples?\\) 1 \\([0-9]+ samples?\\) 0 \\([0-9]+ samples?\\) 63 \\([0-9]+ samples?\\) 0 " --
                      grep "walk:" ${_out}/forward_3nodes/report.md)
set_tests_properties(missions.mission_crazyflie_forward_3nodes_certified PROPERTIES
                     FIXTURES_REQUIRED forward_3nodes_design FIXTURES_SETUP forward_3nodes_flight)
set_tests_properties(missions.mission_crazyflie_forward_3nodes_walk PROPERTIES FIXTURES_REQUIRED forward_3nodes_flight)
# simulate --new-goal reads numbers as every reader does (core::parseDecimal): hex is refused.
tubewalk_mission_test(simulate_new_goal_hex_refused 2 --grep "--new-goal: 0x1,0: must be X,Z \\(two finite decimal numbers"
                      -- ${_tw} simulate ${_ex}/problems/crazyflie_forward_3nodes.yaml --design ${_out}/forward_3nodes_design.json
                      --reference ${_out}/forward_3nodes/reference.csv -o ${_out}/new_goal_hex.csv --replan-at 0.5
                      --new-goal 0x1,0 --mission ${_ex}/missions/crazyflie_forward_3nodes.yaml)
set_tests_properties(missions.simulate_new_goal_hex_refused PROPERTIES FIXTURES_REQUIRED forward_3nodes_flight)
tubewalk_mission_test(montecarlo_forward_3nodes 0 --grep "state constraint violations 0" --grep "input constraint violations 0"
                      --grep "tube exits 0" --grep "unusable QPs 0" --file ${_out}/mc_3nodes/montecarlo.json --
                      ${_tw} montecarlo ${_ex}/missions/crazyflie_forward_3nodes.yaml --runs 8
                      --design ${_out}/forward_3nodes_design.json --out ${_out}/mc_3nodes --no-plots)
set_tests_properties(missions.montecarlo_forward_3nodes PROPERTIES FIXTURES_REQUIRED forward_3nodes_design)

# The main job's flight (the issue-13 target on the 32-cell ring, D = 1e-3) on the design of
# example.problem_forward_32cells_design: certified, 0 violations, 0 tube exits, every QP usable,
# peak speed 0.50 m/s, walk 0 1 0 31 0 with at least 5 consecutive samples in each side node.
tubewalk_mission_test(mission_crazyflie_forward_32cells_certified 0 --grep "certified yes"
                      --grep "violations 0 state / 0 input, tube exits 0" --grep "QP usable ([0-9]+)/\\1,"
                      --grep "walk: 0 1 0 31 0 \\(3 nodes"
                      --file ${_out}/forward_32cells/report.md --file ${_out}/forward_32cells/summary.json --
                      ${_tw} mission ${_ex}/missions/crazyflie_forward_32cells.yaml --design ${_out}/forward_32cells_design.json
                      --out ${_out}/forward_32cells --no-plots)
tubewalk_mission_test(mission_crazyflie_forward_32cells_dwell 0
                      --grep "walk: 0 \\([0-9]+ samples?\\) 1 \\(([5-9]|[1-9][0-9]+) samples\\) 0 \\([0-9]+ samples?\\) 31 \\(([5-9]|[1-9][0-9]+) samples\\) 0 " --
                      grep "walk:" ${_out}/forward_32cells/report.md)
tubewalk_mission_test(mission_crazyflie_forward_32cells_peak 0 --grep "peak_speed.: 0\\.(5|[6-9])" --
                      grep -o "\"peak_speed\": [0-9.]*" ${_out}/forward_32cells/summary.json)
set_tests_properties(missions.mission_crazyflie_forward_32cells_certified PROPERTIES
                     FIXTURES_REQUIRED forward_32cells_design FIXTURES_SETUP forward_32cells_flight)
set_tests_properties(missions.mission_crazyflie_forward_32cells_dwell missions.mission_crazyflie_forward_32cells_peak
                     PROPERTIES FIXTURES_REQUIRED forward_32cells_flight)
tubewalk_mission_test(montecarlo_forward_32cells 0 --grep "state constraint violations 0" --grep "input constraint violations 0"
                      --grep "tube exits 0" --grep "fallback uses 0, unusable QPs 0" --file ${_out}/mc_32cells/montecarlo.json --
                      ${_tw} montecarlo ${_ex}/missions/crazyflie_forward_32cells.yaml --runs 20
                      --design ${_out}/forward_32cells_design.json --out ${_out}/mc_32cells --no-plots)
set_tests_properties(missions.montecarlo_forward_32cells PROPERTIES FIXTURES_REQUIRED forward_32cells_design)

# The flight on the best certified 8-cell design (example.problem_8cells_envelope_design, node 0
# alone, D = 3e-4): certified, 0 violations, 0 tube exits, every QP usable, peak speed 0.25 m/s.
tubewalk_mission_test(mission_crazyflie_8cells_envelope_certified 0 --grep "certified yes"
                      --grep "violations 0 state / 0 input, tube exits 0" --grep "QP usable ([0-9]+)/\\1,"
                      --grep "walk: 0 \\(1 nodes" --file ${_out}/8cells_envelope/summary.json --
                      ${_tw} mission ${_ex}/missions/crazyflie_8cells_envelope.yaml --design ${_out}/8cells_envelope_design.json
                      --out ${_out}/8cells_envelope --no-plots)
set_tests_properties(missions.mission_crazyflie_8cells_envelope_certified PROPERTIES FIXTURES_REQUIRED 8cells_envelope_design)
tubewalk_mission_test(montecarlo_8cells_envelope 0 --grep "state constraint violations 0" --grep "input constraint violations 0"
                      --grep "tube exits 0" --grep "fallback uses 0, unusable QPs 0" --file ${_out}/mc_8cells_envelope/montecarlo.json --
                      ${_tw} montecarlo ${_ex}/missions/crazyflie_8cells_envelope.yaml --runs 20
                      --design ${_out}/8cells_envelope_design.json --out ${_out}/mc_8cells_envelope --no-plots)
set_tests_properties(missions.montecarlo_8cells_envelope PROPERTIES FIXTURES_REQUIRED 8cells_envelope_design)

# --no-sets with a design that has tube sets (issue 16): the flight uses none of them (untightened,
# not certified) and nothing on it speaks of a guaranteed bound.
tubewalk_mission_test(mission_crazyflie_forward_3nodes_no_sets 0 --grep "certified no \\(no tube sets: untightened constraints\\)"
                      --grep "violations 0 state" --grep-not "guaranteed"
                      --file ${_out}/forward_3nodes_no_sets/report.md --
                      ${_tw} mission ${_ex}/missions/crazyflie_forward_3nodes.yaml --design ${_out}/forward_3nodes_design.json
                      --out ${_out}/forward_3nodes_no_sets --no-sets --extra-samples 5)
add_test(NAME missions.mission_crazyflie_forward_3nodes_no_sets_report
         COMMAND bash ${_expect} 0 --grep "tube sets: not computed" --grep "constraint ΔX \\(not guaranteed\\)"
                 --grep-not "guaranteed bound" --grep-not "Z_x robust positive invariance" --
                 cat ${_out}/forward_3nodes_no_sets/report.md ${_out}/forward_3nodes_no_sets/design.json)
set_tests_properties(missions.mission_crazyflie_forward_3nodes_no_sets PROPERTIES
                     FIXTURES_REQUIRED forward_3nodes_design FIXTURES_SETUP forward_3nodes_no_sets_flight)
set_tests_properties(missions.mission_crazyflie_forward_3nodes_no_sets_report PROPERTIES
                     LABELS "missions;examples;quick" FIXTURES_REQUIRED forward_3nodes_no_sets_flight)

# --out written atomically (decision 91): a second writer of the same directory is refused with the
# directory's name (here the lock is held by flock(1) as another tubewalk would hold it), and a run
# that fails leaves no directory behind (it used to leave an empty or half-written one).
find_program(_flock flock)
if(_flock)
  add_test(NAME missions.out_locked_by_another_writer
           COMMAND bash ${_expect} 2 --grep "--out: .*locked_run.*being written by another tubewalk process" --
                   ${_flock} ${_out}/.locked_run.tubewalk-lock
                   ${_tw} mission ${_ex}/missions/crazyflie_forward.yaml --out ${_out}/locked_run --no-sets --no-plots)
  set_tests_properties(missions.out_locked_by_another_writer PROPERTIES LABELS "missions;quick;asan-cli" TIMEOUT 60)
endif()
add_test(NAME missions.out_failed_run_leaves_no_directory
         COMMAND sh -c "rm -rf '${_out}/failed_run' && '$<TARGET_FILE:tubewalk_cli>' mission '${_ex}/missions/crazyflie_forward.yaml' --design '${_out}/no-such-design.json' --out '${_out}/failed_run' --no-plots --quiet 2>/dev/null
                        test $? -eq 2 && test ! -e '${_out}/failed_run' && test -z \"$(ls -A '${_out}' | grep failed_run)\"")
set_tests_properties(missions.out_failed_run_leaves_no_directory PROPERTIES LABELS "missions;quick;asan-cli" TIMEOUT 60)

# Plots (issue 16): the scripts a mission writes beside its PNGs, checked by tests/missions/check_plots.py
# (tube around the nominal, units, walk panel, every line inside its frame, x̄₀/ū₀ in log.csv).
find_program(_python3 python3)
if(_python3)
  tubewalk_mission_test(mission_crazyflie_forward_3nodes_plots 0 --grep "violations 0 state" --file ${_out}/forward_3nodes_plots/states.gp --
                        ${_tw} mission ${_ex}/missions/crazyflie_forward_3nodes.yaml --design ${_out}/forward_3nodes_design.json
                        --out ${_out}/forward_3nodes_plots --extra-samples 5)
  set_tests_properties(missions.mission_crazyflie_forward_3nodes_plots PROPERTIES
                       FIXTURES_REQUIRED forward_3nodes_design FIXTURES_SETUP forward_3nodes_plots)
  add_test(NAME missions.plot_scripts_with_tube
           COMMAND ${_python3} ${CMAKE_CURRENT_SOURCE_DIR}/check_plots.py ${_out}/forward_3nodes_plots --tube)
  set_tests_properties(missions.plot_scripts_with_tube PROPERTIES LABELS "missions;quick" FIXTURES_REQUIRED forward_3nodes_plots)
  add_test(NAME missions.plot_scripts_no_sets
           COMMAND ${_python3} ${CMAKE_CURRENT_SOURCE_DIR}/check_plots.py ${_out}/forward_3nodes_no_sets)
  set_tests_properties(missions.plot_scripts_no_sets PROPERTIES LABELS "missions;quick" FIXTURES_REQUIRED forward_3nodes_no_sets_flight)
endif()

# Horizon-study reader (issue 16): every rule broken exits 2 with FILE:LINE: field: value: rule.
set(_sd ${CMAKE_CURRENT_SOURCE_DIR}/data)
foreach(case_grep
    "duplicate_key|study_duplicate_key.yaml:5: runs: \\(empty\\): duplicate key"
    "hex_penalty|study_hex_penalty.yaml:4: penalties: 0x10L: must be lmi, L or <positive number>L"
    "threads|study_threads.yaml:4: threads: 100000: must be an integer in \\[0, 256\\]"
    "missing_mission|study_missing_mission.yaml:2: mission: no_such_mission.yaml: must be a mission file"
    "fraction_horizon|study_fraction_horizon.yaml:3: horizons: 2.5: must be an integer in \\[1, 50\\]"
    # beyond long long: std::stoll threw (exit 1, "internal error: stoll"; fuzz campaign, decision 115)
    "huge_seed|study_huge_seed.yaml:4: seed: 9223372036854775808: must be an integer in \\[0, 9223372036854775807\\]")
  string(REPLACE "|" ";" _pair "${case_grep}")
  list(GET _pair 0 _case)
  list(GET _pair 1 _grep)
  add_test(NAME missions.study_reader_${_case}
           COMMAND bash ${_expect} 2 --grep "${_grep}" -- ${_tw} study ${_sd}/study_${_case}.yaml --out ${_out}/study_reader_${_case})
  set_tests_properties(missions.study_reader_${_case} PROPERTIES LABELS "missions;quick;asan-cli" TIMEOUT 60)
endforeach()
