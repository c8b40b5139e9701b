tubewalk_add_module(graph
  PUBLIC_DEPS tubewalk::core)
