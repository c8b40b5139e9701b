tubewalk_add_test(tubewalk_core_tests
  SOURCES test_models.cpp test_sets.cpp test_artifact.cpp test_budget.cpp test_readers.cpp test_output_dir.cpp
          test_eigen_alignment.cpp
  LIBS tubewalk::core
  LABELS "core;quick;asan-unit")
