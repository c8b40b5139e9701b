tubewalk_add_module(runtime
  SOURCES src/scheduler.cpp src/plant.cpp
  PUBLIC_DEPS tubewalk::core)
