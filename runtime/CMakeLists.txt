tubewalk_add_module(runtime
  SOURCES src/scheduler.cpp src/plant.cpp src/mpc.cpp src/simulator.cpp
  PUBLIC_DEPS tubewalk::core)
