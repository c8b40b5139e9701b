tubewalk_add_module(design
  PUBLIC_DEPS tubewalk::graph tubewalk::core)
