tubewalk_add_test(tubewalk_design_lmi_tests
  SOURCES test_lmi.cpp test_interval.cpp test_polytope.cpp
  LIBS tubewalk::design tubewalk::core
  LABELS "design;quick")
tubewalk_add_test(tubewalk_design_problem_tests
  SOURCES test_design.cpp
  LIBS tubewalk::design tubewalk::graph
  LABELS "design;quick")
tubewalk_add_test(tubewalk_design_ring_tests
  SOURCES test_design_ring.cpp
  LIBS tubewalk::design tubewalk::graph
  LABELS "design;slow")
tubewalk_add_test(tubewalk_design_study_tests
  SOURCES test_study.cpp
  LIBS tubewalk::design
  LABELS "design;quick")
tubewalk_add_test(tubewalk_yaml_model_tests
  SOURCES test_yaml_model.cpp
  LIBS tubewalk::design tubewalk::graph
  LABELS "design;slow;models")
tubewalk_add_test(tubewalk_design_lmi_tube_tests
  SOURCES test_lmi_tube.cpp
  LIBS tubewalk::design tubewalk::core
  LABELS "design;quick;envelope")
tubewalk_add_test(tubewalk_design_envelope_tests
  SOURCES test_envelope_study.cpp
  LIBS tubewalk::design tubewalk::graph
  LABELS "design;quick;envelope")
