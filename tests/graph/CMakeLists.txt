tubewalk_add_test(tubewalk_graph_tests
  SOURCES test_partition_graph.cpp test_problem.cpp
  LIBS tubewalk::graph
  LABELS "graph;quick;asan-cli")

# The command line as a user runs it (needs the apps).
if(TARGET tubewalk_cli)
  tubewalk_add_test(tubewalk_graph_cli_tests
    SOURCES test_cli.cpp
    LIBS nlohmann_json::nlohmann_json
    LABELS "graph;quick;asan-cli")
  add_dependencies(tubewalk_graph_cli_tests tubewalk_cli)
  target_compile_definitions(tubewalk_graph_cli_tests PRIVATE TUBEWALK_CLI="$<TARGET_FILE:tubewalk_cli>")
endif()
