tubewalk_add_test(tubewalk_sets_tests
  SOURCES test_sets_lp.cpp test_sets_rpi.cpp test_sets_moas.cpp test_sets_pipeline.cpp test_sets_mismatch.cpp
          test_sets_verify.cpp test_sets_pernode.cpp
  LIBS tubewalk::design tubewalk_ext_glpk
  LABELS "sets;quick")

# Forward drone problem (runs the LMI design first: ~5-20 s on a loaded machine).
tubewalk_add_test(tubewalk_sets_drone_tests
  SOURCES test_sets_drone.cpp test_sets_drone_tube.cpp
  LIBS tubewalk::design
  LABELS "sets;slow")

# Three-node tube problem (crazyflie_forward_3nodes.yaml): LMI design, sets (~30 s), LP re-checks
# and Monte-Carlo of the nonlinear loop in one test.
tubewalk_add_test(tubewalk_sets_graph_tests
  SOURCES test_sets_drone_graph.cpp test_sets_drone_pernode.cpp
  LIBS tubewalk::design
  LABELS "sets;slow")

# W parts against true one-step errors of the RK4 plant (issue 13: certified envelope).
tubewalk_add_test(tubewalk_sets_wparts_tests KEEP_OPT
  SOURCES test_sets_wparts.cpp
  LIBS tubewalk::design tubewalk::graph
  LABELS "sets;quick;envelope")

# The gain-independent robust-control-invariance bound (decision 148): exact scalar answers and a
# certified drone tube inside it.
tubewalk_add_test(tubewalk_sets_rci_tests
  SOURCES test_sets_rci.cpp
  LIBS tubewalk::design
  LABELS "sets;quick;envelope")
