tubewalk_add_module(planning
  PUBLIC_DEPS tubewalk::graph tubewalk::core)
