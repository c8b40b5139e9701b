# Every example YAML runs under ctest in a quick mode (label `examples`): problems through
# `graph` and `design`, missions through `plan` (here) and `mission` / `montecarlo`, horizon studies
# through `study --quick` (tests/missions/, labels `missions;examples`), other studies here.
set(_tw $<TARGET_FILE:tubewalk_cli>)
set(_expect ${PROJECT_SOURCE_DIR}/tests/integration/expect_exit.sh)
set(_ex ${CMAKE_CURRENT_SOURCE_DIR})
set(_out ${PROJECT_BINARY_DIR}/examples-out)
file(MAKE_DIRECTORY ${_out})
# The slow design set-ups that quick tests need as fixtures (the three-node and 32-cell designs):
# a sanitizer tree runs them with the Release CLI given here (scripts/asan-ci.sh passes build/'s
# when it exists, decision 143), so that the preset's `slow` exclusion holds while their quick
# dependants (mission, simulate, montecarlo, plots on a multi-node design) still run under the
# sanitizers. Empty: this tree's own CLI.
set(TUBEWALK_SETUP_CLI "" CACHE FILEPATH "tubewalk CLI that runs the slow design fixtures (empty: this tree's)")
if(TUBEWALK_SETUP_CLI)
  set(_tw_setup ${TUBEWALK_SETUP_CLI})
else()
  set(_tw_setup ${_tw})
endif()

function(tubewalk_example_test name code)
  add_test(NAME example.${name} COMMAND bash ${_expect} ${code} ${ARGN})
  set_tests_properties(example.${name} PROPERTIES LABELS "examples;quick" TIMEOUT 600)
endfunction()

# Problems.
tubewalk_example_test(problem_8cells_graph 0 --grep "8 nodes" -- ${_tw} graph ${_ex}/problems/crazyflie_8cells.yaml)
tubewalk_example_test(problem_forward_graph 0 --grep "3 nodes" -- ${_tw} graph ${_ex}/problems/crazyflie_forward.yaml)
tubewalk_example_test(problem_8cells_design 3 --grep "infeasible" -- ${_tw} design ${_ex}/problems/crazyflie_8cells.yaml
                      --no-sets -o ${_out}/ring_design.json)
# The paper's 8-cell forward problem: LMI certified, tube sets infeasible (minimal-RPI bound), exit 3.
tubewalk_example_test(problem_forward_design 3 --grep "LMI certified, tube sets NOT certified" --grep "needs at least"
                      --file ${_out}/forward_8cells_design.json --
                      ${_tw} design ${_ex}/problems/crazyflie_forward.yaml -o ${_out}/forward_8cells_design.json)
# The paper's graph at the issue-13 target (crazyflie_8cells_tube.yaml): LMI certified, tube sets
# infeasible, and the gain-independent bound (decision 148) proves that no gains and no tube can
# certify it under these bounds (~25 s, label slow).
tubewalk_example_test(problem_8cells_tube_any_gains 3 --grep "LMI certified, tube sets NOT certified"
                      --grep "gain-independent bound .robust control invariance, box outer approximation.: EMPTY at node"
                      -- ${_tw} design ${_ex}/problems/crazyflie_8cells_tube.yaml -q -o ${_out}/8cells_tube_design.json)
set_tests_properties(example.problem_8cells_tube_any_gains PROPERTIES LABELS "examples;slow;envelope")
# The tube problem of the paper's mission: every link proved, certified end to end (decision 106:
# the plant-corrected polytope leaves only the fit's proved remainder in W).
tubewalk_example_test(problem_forward_tube_graph 0 --grep "1 nodes" -- ${_tw} graph ${_ex}/problems/crazyflie_forward_tube.yaml)
tubewalk_example_test(problem_forward_tube_design 0 --grep "LMI and tube sets proved. certified: true" --grep "RPI proved"
                      --grep "X_f\\(0\\): [0-9]+ rows.*invariant yes for every vertex loop"
                      --grep "W: (discretisation-error change +proved +ok.*remainder of the fitted plant correction|linearisation remainder .second order. +proved +ok.*fit residual)"
                      --grep-not "sampled +ok" --file ${_out}/forward_design.json --
                      ${_tw} design ${_ex}/problems/crazyflie_forward_tube.yaml -o ${_out}/forward_design.json)
# Custom 16-cell partition (unequal cells, fine around hover): 8 used cells, LMI (9) certified.
tubewalk_example_test(problem_16cells_graph 0 --grep "8 nodes" -- ${_tw} graph ${_ex}/problems/crazyflie_16cells.yaml)
tubewalk_example_test(problem_16cells_design 0 --grep "certificate: holds" --file ${_out}/16cells_design.json --
                      ${_tw} design ${_ex}/problems/crazyflie_16cells.yaml --no-sets -o ${_out}/16cells_design.json)

# A YAML model on the whole ring (examples/models/unicycle.yaml, the slip unicycle): 8 heading
# nodes, LMI (9) and tube sets proved with every part of W proved (no sampled link); the loop
# mission reuses the design, drives the walk 0 1 ... 7 0 (every visit >= 5 samples) with 0
# violations and 0 tube exits, and a 20-run Monte-Carlo of it (the 1000-run one: docs/results.md).
# The design takes ~30 s on one core (label slow).
tubewalk_example_test(problem_unicycle_ring_graph 0 --grep "nodes: 8" -- ${_tw} graph ${_ex}/problems/unicycle_ring.yaml)
tubewalk_example_test(problem_unicycle_ring_design 0 --grep "LMI and tube sets proved. certified: true" --grep "RPI proved"
                      --grep "W: (discretisation-error change|linearisation remainder .second order.) +proved +ok" --grep-not "sampled +ok"
                      --file ${_out}/unicycle_ring_design.json --
                      ${_tw} design ${_ex}/problems/unicycle_ring.yaml -o ${_out}/unicycle_ring_design.json)
tubewalk_example_test(mission_unicycle_loop 0
                      --grep "certified yes, [0-9]+ samples, violations 0 state / 0 input, tube exits 0"
                      --grep "walk: 0 1 2 3 4 5 6 7 0 \\(8 nodes, shortest visit ([5-9]|[1-9][0-9]+) samples\\)"
                      --file ${_out}/unicycle_loop/summary.json --file ${_out}/unicycle_loop/cells.png --
                      ${_tw} mission ${_ex}/missions/unicycle_loop.yaml --design ${_out}/unicycle_ring_design.json
                      --out ${_out}/unicycle_loop)
tubewalk_example_test(montecarlo_unicycle_loop 0 --grep "20 runs" --grep "state constraint violations 0 \\(runs 0\\)"
                      --grep "input constraint violations 0 \\(runs 0\\)" --grep "tube exits 0 \\(runs 0\\)"
                      --grep "fallback uses 0, unusable QPs 0" --file ${_out}/unicycle_loop_mc/montecarlo.json --
                      ${_tw} montecarlo ${_ex}/missions/unicycle_loop.yaml --runs 20 --seed 7
                      --design ${_out}/unicycle_ring_design.json --out ${_out}/unicycle_loop_mc --quiet)
set_tests_properties(example.problem_unicycle_ring_design PROPERTIES FIXTURES_SETUP unicycle_ring_design
                     LABELS "examples;slow")
# summary.json of the loop: certified, the walk's 8 nodes, no violations, no tube exits, no fallback.
tubewalk_example_test(mission_unicycle_loop_summary 0 --grep "\"certified\": true" --grep "\"nodes_visited\": 8,"
                      --grep "\"state_constraint_violations\": 0," --grep "\"input_constraint_violations\": 0,"
                      --grep "\"tube_exits\": 0," --grep "\"fallback\": 0," --grep "\"dwell\": [{]" --
                      cat ${_out}/unicycle_loop/summary.json)
set_tests_properties(example.mission_unicycle_loop PROPERTIES FIXTURES_SETUP unicycle_loop_flight)
set_tests_properties(example.mission_unicycle_loop_summary PROPERTIES FIXTURES_REQUIRED unicycle_loop_flight
                     LABELS "examples;slow")
set_tests_properties(example.mission_unicycle_loop example.montecarlo_unicycle_loop PROPERTIES
                     FIXTURES_REQUIRED unicycle_ring_design LABELS "examples;slow")
# The pendulum swings between the equilibria -0.7 and +0.7 rad through 5 cells of a 16-cell ring
# (examples/problems/pendulum_swing.yaml): designed, planned and flown in a few seconds.
tubewalk_example_test(mission_pendulum_swing 0
                      --grep "certified yes, [0-9]+ samples, violations 0 state / 0 input, tube exits 0"
                      --grep "walk: 14 15 0 1 2 "
                      --file ${_out}/pendulum_swing/summary.json --
                      ${_tw} mission ${_ex}/missions/pendulum_swing.yaml --out ${_out}/pendulum_swing)

# Missions.
tubewalk_example_test(mission_forward_plan 0 --file ${_out}/forward_ref.csv --
                      ${_tw} plan ${_ex}/missions/crazyflie_forward.yaml -o ${_out}/forward_ref.csv)
tubewalk_example_test(mission_obstacle_plan 0 --file ${_out}/obstacle_ref.csv --
                      ${_tw} plan ${_ex}/missions/obstacle.yaml -o ${_out}/obstacle_ref.csv)
# Studies.
tubewalk_example_test(study_cells_vs_pitch_error 0 --file ${_out}/study_cells_vs_pitch_error/study.md --
                      ${_tw} study ${_ex}/studies/cells_vs_pitch_error.yaml --out ${_out}/study_cells_vs_pitch_error
                      --quick --quiet)
# studies/forward_sector.yaml is the studies' base problem (an interval partition of the sector).
tubewalk_example_test(study_base_forward_sector_design 0 --grep "certif" --
                      ${_tw} design ${_ex}/studies/forward_sector.yaml --no-sets -o ${_out}/forward_sector.json)
# Online replanning from the simulator: the forward flight is re-targeted to x = 0.5 m at t = 6 s,
# planned beside the loop (issue 18; the planner settings of the goal-change mission, same problem),
# the loop at T_s x 0.5 of wall time. A deadline Ipopt never reaches and a first splice 1 s ahead
# (a late plan is retried): adoption does not depend on the machine's load.
# Under ASan+UBSan the planner's solve is several times slower and the stage runs beside other
# tests: in one fresh-clone run at load 5-6 the splice had passed after 2 attempts (exit 3). There
# the loop runs at T_s x 2 (4x the wall slack; one run: adopted after 1 attempt, 37 s wall, 1.4 CPU
# s); the Release run keeps T_s x 0.5 (decision 138).
if(TUBEWALK_SANITIZE)
  set(_tw_replan_scale 2)
else()
  set(_tw_replan_scale 0.5)
endif()
tubewalk_example_test(mission_forward_replan 0 --grep "replanned online to [(]0.5, 0[)] at t = 6 s: adopted at sample"
                      --file ${_out}/replan_log.csv --
                      ${_tw} simulate ${_ex}/problems/crazyflie_forward_tube.yaml --design ${_out}/forward_design.json
                      --reference ${_out}/forward_ref.csv -o ${_out}/replan_log.csv
                      --mission ${_ex}/missions/crazyflie_forward_goal_changes.yaml --replan-at 6 --new-goal 0.5,0
                      --disturbance uniform --time-scale ${_tw_replan_scale} --replan-deadline 60 --replan-latency 1)
# simulate flies with disturbances by default (uniform in D, seed 1), and says so (issue 16).
tubewalk_example_test(simulate_default_disturbance 0 --grep "disturbance uniform \\(seed 1\\)" --file ${_out}/default_log.csv --
                      ${_tw} simulate ${_ex}/problems/crazyflie_forward_tube.yaml --design ${_out}/forward_design.json
                      --reference ${_out}/forward_ref.csv -o ${_out}/default_log.csv)
set_tests_properties(example.simulate_default_disturbance PROPERTIES FIXTURES_REQUIRED "forward_design;forward_ref")
set_tests_properties(example.problem_forward_tube_design PROPERTIES FIXTURES_SETUP forward_design)
set_tests_properties(example.mission_forward_plan PROPERTIES FIXTURES_SETUP forward_ref)
set_tests_properties(example.mission_forward_replan PROPERTIES FIXTURES_REQUIRED "forward_design;forward_ref")
# The QP of step 100 of the forward flight on the tube design (docs/qp-format.md): tube-start and
# terminal polytopes (220 inequality rows), solved by the screening phase.
tubewalk_example_test(qp_dump_forward 0 --grep "QP solved" --file ${_out}/forward_qp.json --
                      ${_tw} qp-dump ${_ex}/problems/crazyflie_forward_tube.yaml --design ${_out}/forward_design.json
                      --reference ${_out}/forward_ref.csv --step 100 --offset z=0.05 --disturbance uniform
                      -o ${_out}/forward_qp.json)
set_tests_properties(example.qp_dump_forward PROPERTIES FIXTURES_REQUIRED "forward_design;forward_ref")

# The three-node tube problem and its forward flight (docs/results.md): LMI and tube sets proved
# on nodes {63, 0, 1} of a 64-cell ring with every part of W proved (no SAMPLED part), X_f(i) =
# alpha Z_x (the maximal sets empty out, docs/decisions.md 48, 108); the flight walks 0 1 0 63 0
# with 0 violations and 0 tube exits. The design
# takes ~35 s (label slow); the mission reuses it.
tubewalk_example_test(problem_forward_3nodes_graph 0 --grep "nodes: 3" -- ${_tw} graph ${_ex}/problems/crazyflie_forward_3nodes.yaml)
tubewalk_example_test(problem_forward_3nodes_design 0 --grep "LMI and tube sets proved" --grep "RPI proved"
                      --grep "X_f\\(63\\): [0-9]+ rows \\([0-9.]+ Z_x\\), invariant yes"
                      --grep "^certified: true" --grep "W part \\[PROVED\\] (discretisation-error change|linearisation remainder)" --grep-not "SAMPLED"
                      --file ${_out}/forward_3nodes_design.json --
                      ${_tw_setup} design ${_ex}/problems/crazyflie_forward_3nodes.yaml -o ${_out}/forward_3nodes_design.json)
set_tests_properties(example.problem_forward_3nodes_design PROPERTIES FIXTURES_SETUP forward_3nodes_design
                     LABELS "examples;slow")
# The flight target on the coarsest ring that certifies it (issue 13 item 5, decision 140): nodes
# {31, 0, 1} of a 32-cell ring, D = 1e-3, every part of W proved (the linearisation part by its
# second-order remainder), ~50 s (label slow); the flight reuses it (tests/missions).
tubewalk_example_test(problem_forward_32cells_design 0 --grep "LMI and tube sets proved" --grep "RPI proved"
                      --grep "^certified: true" --grep "W part \\[PROVED\\] linearisation remainder \\(second order\\)"
                      --grep "W part \\[GIVEN\\] D .*x=0.002 z=0.002 theta=0.002 v_f=0.002 v_u=0.002" --grep-not "SAMPLED"
                      --file ${_out}/forward_32cells_design.json --
                      ${_tw_setup} design ${_ex}/problems/crazyflie_forward_32cells.yaml -o ${_out}/forward_32cells_design.json)
set_tests_properties(example.problem_forward_32cells_design PROPERTIES FIXTURES_SETUP forward_32cells_design
                     LABELS "examples;slow")
# The best certified design on the paper's 8-cell ring (issue 13, docs/results.md "Session 11"):
# node 0 alone, D = 3e-4, |v_f| <= 0.5 m/s, every part of W proved, ~5 s; the flight reuses it
# (tests/missions).
tubewalk_example_test(problem_8cells_envelope_design 0 --grep "LMI and tube sets proved" --grep "RPI proved"
                      --grep "^certified: true" --grep "W part \\[PROVED\\] linearisation remainder \\(second order\\)"
                      --grep "W part \\[GIVEN\\] D .*x=0.0006 z=0.0006 theta=0.0006 v_f=0.0006 v_u=0.0006" --grep-not "SAMPLED"
                      --file ${_out}/8cells_envelope_design.json --
                      ${_tw} design ${_ex}/problems/crazyflie_8cells_envelope.yaml -o ${_out}/8cells_envelope_design.json)
set_tests_properties(example.problem_8cells_envelope_design PROPERTIES FIXTURES_SETUP 8cells_envelope_design)
# Envelope studies (type: envelope, docs/study-format.md). A tiny one through the CLI (quick), and
# the shipped ones in quick mode (every design has tube sets: minutes, label slow).
tubewalk_example_test(study_envelope_tiny 0 --grep "disturbance: certified at [0-9.]+, fails at [0-9.]+"
                      --grep "cells: certified at [0-9]+"
                      --file ${_out}/study_envelope_tiny/envelope.csv --file ${_out}/study_envelope_tiny/envelope.md
                      --file ${_out}/study_envelope_tiny/envelope_summary.csv --
                      ${_tw} study ${PROJECT_SOURCE_DIR}/tests/design/data/envelope_tiny.yaml
                      --out ${_out}/study_envelope_tiny --quiet)
set_tests_properties(example.study_envelope_tiny PROPERTIES LABELS "examples;quick;envelope")
# The shipped envelope studies take 5 to 25 minutes each on 2 cores: registered only with
# -DTUBEWALK_LONG_TESTS=ON (docs/results.md has their figures and commands).
if(TUBEWALK_LONG_TESTS)
tubewalk_example_test(study_envelope_8cells 0 --grep "disturbance: " --grep "speed: "
                      --file ${_out}/study_envelope_8cells/envelope.csv --file ${_out}/study_envelope_8cells/envelope.md --
                      ${_tw} study ${_ex}/studies/envelope_8cells.yaml --out ${_out}/study_envelope_8cells --quick --quiet)
tubewalk_example_test(study_envelope_ring 0 --grep "cells: "
                      --file ${_out}/study_envelope_ring/envelope.csv --file ${_out}/study_envelope_ring/envelope.md --
                      ${_tw} study ${_ex}/studies/envelope_ring.yaml --out ${_out}/study_envelope_ring --quick --quiet)
set_tests_properties(example.study_envelope_8cells example.study_envelope_ring PROPERTIES
                     LABELS "examples;slow;envelope" TIMEOUT 3600)
endif()
