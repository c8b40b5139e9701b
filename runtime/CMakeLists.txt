tubewalk_add_module(runtime
  PUBLIC_DEPS tubewalk::core)
