tubewalk_add_module(graph
  SOURCES
    src/partition_graph.cpp
    src/model_yaml.cpp
    src/problem.cpp
  PUBLIC_DEPS tubewalk::core
  PRIVATE_DEPS yaml-cpp Boost::headers Boost::graph)
