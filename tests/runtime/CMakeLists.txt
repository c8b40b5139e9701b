# Runtime loop: scheduler, tube MPC step, closed-loop simulator.
tubewalk_add_test(tubewalk_runtime_loop_tests
  SOURCES test_scheduler.cpp test_plant.cpp
  LIBS tubewalk::runtime
  LABELS "runtime;quick")
