tubewalk_add_test(tubewalk_planning_tests
  SOURCES test_trajectory_optimizer.cpp test_kinodynamic.cpp test_missions.cpp
  LIBS tubewalk::planning
  LABELS "planning;quick")
