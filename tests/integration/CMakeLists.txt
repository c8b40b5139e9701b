# Command-line behaviour of issue 17: progress lines of `design` and `plan` (captured from
# stderr) and `--time-limit` ending a hopeless tube-set computation with exit 3 and its reason.
set(_tw $<TARGET_FILE:tubewalk_cli>)
set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.sh)
set(_ex ${PROJECT_SOURCE_DIR}/examples)
set(_out ${CMAKE_CURRENT_BINARY_DIR}/out)
file(MAKE_DIRECTORY ${_out})

# design: phases, SDP iterations, RPI iterations with tau, terminal-set rounds (--terminal maximal:
# the problem file says scaled_tube since decision 165, which has no rounds).
add_test(NAME progress.design
         COMMAND bash ${_expect} 0 --grep "^\\[design +[0-9.]+ s\\] design: Jacobian polytopes of 1 nodes"
                 --grep "^\\[design +[0-9.]+ s\\] LMI: SDP iteration 1, primal"
                 --grep "^\\[design +[0-9.]+ s\\] design: certificate holds"
                 --grep "^\\[design +[0-9.]+ s\\] tube sets: RPI iteration 1/[0-9]+, tau = "
                 --grep "^\\[design +[0-9.]+ s\\] tube sets: terminal-set round 1, [0-9]+ rows"
                 -- ${_tw} design ${_ex}/problems/crazyflie_forward_tube.yaml --samples 0 --terminal maximal
                 -o ${_out}/progress_design.json)
set_tests_properties(progress.design PROPERTIES LABELS "design;quick" TIMEOUT 300)
# -q: no progress lines.
add_test(NAME progress.design_quiet
         COMMAND bash ${_expect} 0 --grep "^certified" --grep-not "^\\[design"
                 -- ${_tw} design ${_ex}/problems/crazyflie_forward_tube.yaml --samples 0 --no-sets -q)
set_tests_properties(progress.design_quiet PROPERTIES LABELS "design;quick" TIMEOUT 300)
# plan: OMPL and Ipopt phases and iterations (the obstacle mission plans with OMPL first).
add_test(NAME progress.plan
         COMMAND bash ${_expect} 0 --grep "^\\[plan +[0-9.]+ s\\] plan: OMPL kinodynamic planner on cells"
                 --grep "^\\[plan +[0-9.]+ s\\] plan: OMPL iteration [0-9]+, "
                 --grep "^\\[plan +[0-9.]+ s\\] plan: Ipopt multiple shooting from the OMPL path"
                 --grep "^\\[plan +[0-9.]+ s\\] plan: Ipopt iteration 0, objective"
                 -- ${_tw} plan ${_ex}/missions/obstacle.yaml -o ${_out}/progress_plan.csv)
set_tests_properties(progress.plan PROPERTIES LABELS "planning;quick" TIMEOUT 300)
# --time-limit: the hopeless RPI of the 12-cell ring on {11, 0, 1} ends with exit 3 and the reason (15 s: the LMI phase takes ~3 s, ~9 s on a loaded machine).
add_test(NAME time_limit.hopeless_sets
         COMMAND bash ${_expect} 3 --grep "^stopped: the time limit of 15 s reached in the tube sets"
                 --grep "certified: the LMI \\(9\\) on 3 nodes" --grep "not certified: the tube sets"
                 --grep "to change: raise --time-limit"
                 -- ${_tw} design ${CMAKE_CURRENT_SOURCE_DIR}/data/ring12_tube.yaml --time-limit 15 -q)
set_tests_properties(time_limit.hopeless_sets PROPERTIES LABELS "design;slow" TIMEOUT 300)

# `export --out` and `sets --plot` written atomically (decision 114): kept files and time stamps,
# an unchanged re-export rewrites nothing, a second writer is refused, a failed plot publishes nothing.
find_program(_flock flock)
find_program(_gnuplot gnuplot)
if(_flock AND _gnuplot)
  add_test(NAME out_atomic.export_and_sets_plot
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_atomic.sh ${_tw}
                   ${PROJECT_SOURCE_DIR}/tests/fuzz/seeds/design/forward_tube.json ${_out}/out_atomic)
  set_tests_properties(out_atomic.export_and_sets_plot PROPERTIES LABELS "apps;quick;asan-cli" TIMEOUT 120)
endif()

# `tubewalk check` reads a study as `tubewalk study` does (decision 115): envelope studies were
# refused ("type: envelope: must be horizon") and a horizon study's own keys were never read.
add_test(NAME check.study_envelope_is_a_study
         COMMAND bash ${_expect} 0 --grep "envelope_8cells.yaml: ok: envelope study on .*crazyflie_8cells_tube.yaml"
                 -- ${_tw} check --kind study ${_ex}/studies/envelope_8cells.yaml)
# Per-node tubes (decisions 132, 134): the export refuses a per-node design and names sets.tube; a
# per-node artifact with a node's offsets one short is refused by the reader with its line. The two
# files are tests/fuzz/seeds/design/forward_tube.json with box Z_x and X_f (12 rows) and per-node fields.
add_test(NAME export.per_node_tube_refused
         COMMAND bash ${_expect} 2 --grep "sets.tube: per_node: the firmware export takes one common tube: re-design the problem with .sets: .tube: common.."
                 -- ${_tw} export ${CMAKE_CURRENT_SOURCE_DIR}/data/forward_tube_pernode.json --out ${_out}/export_per_node)
add_test(NAME design_reader.per_node_offsets_malformed
         COMMAND bash ${_expect} 2 --grep "forward_tube_pernode_bad.json:442: nodes.0..tube_offsets: 11 entries: must have 12 entries .one per row of sets.rpi.H."
                 -- ${_tw} export ${CMAKE_CURRENT_SOURCE_DIR}/data/forward_tube_pernode_bad.json --out ${_out}/export_per_node_bad)
set_tests_properties(export.per_node_tube_refused design_reader.per_node_offsets_malformed
                     PROPERTIES LABELS "apps;quick;asan-cli" TIMEOUT 60)
# A mission on a per-node design (decisions 131, 132): the path graph 63 <-> 0 <-> 1, certified, the walk
# on the path, no tube exit (design ~100 s, plan, flight).
add_test(NAME mission.per_node_tubes
         COMMAND bash ${_expect} 0 --grep "certified yes, .*tube exits 0, " --grep "walk: 0 1 0 63 0"
                 -- ${_tw} mission ${PROJECT_SOURCE_DIR}/tests/sets/data/forward_3nodes_path_mission.yaml
                    --out ${_out}/mission_per_node --no-plots)
set_tests_properties(mission.per_node_tubes PROPERTIES LABELS "apps;slow" TIMEOUT 900)
# The sets.tube grid axis (word values, decision 133) reads and is checked by the problem reader.
add_test(NAME check.study_envelope_tube_axis
         COMMAND bash ${_expect} 0 --grep "envelope_8cells_tubes.yaml: ok: envelope study on .*crazyflie_8cells_tube.yaml"
                 -- ${_tw} check --kind study ${_ex}/studies/envelope_8cells_tubes.yaml)
add_test(NAME check.study_horizon_reads_its_keys
         COMMAND bash ${_expect} 2 --grep "^error: .*horizon_twice.yaml:6: horizons: 2: appears twice$"
                 -- ${_tw} check ${CMAKE_CURRENT_SOURCE_DIR}/data/horizon_twice.yaml)
add_test(NAME check.study_horizon_ok
         COMMAND bash ${_expect} 0 --grep "horizon.yaml: ok: horizon study of .*crazyflie_forward.yaml"
                 -- ${_tw} check --kind study ${_ex}/studies/horizon.yaml)
set_tests_properties(check.study_envelope_is_a_study check.study_envelope_tube_axis check.study_horizon_reads_its_keys check.study_horizon_ok
                     PROPERTIES LABELS "apps;quick;asan-cli" TIMEOUT 60)
