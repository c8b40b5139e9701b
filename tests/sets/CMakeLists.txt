tubewalk_add_test(tubewalk_sets_tests
  SOURCES test_sets_lp.cpp test_sets_rpi.cpp test_sets_moas.cpp test_sets_pipeline.cpp
  LIBS tubewalk::design
  LABELS "sets;quick")
