tubewalk_add_test(tubewalk_graph_tests
  SOURCES test_partition_graph.cpp test_problem.cpp
  LIBS tubewalk::graph
  LABELS "graph;quick")
