# Runtime loop: scheduler, tube MPC step, closed-loop simulator.
tubewalk_add_test(tubewalk_runtime_loop_tests
  SOURCES test_scheduler.cpp test_plant.cpp test_mpc.cpp test_closed_loop.cpp test_adoption.cpp
  LIBS tubewalk::runtime
  LABELS "runtime;quick;asan-unit")
# Own executable: it replaces malloc and operator new for the whole process. Not under ASan
# (decision 113): its malloc forwards to glibc's __libc_malloc, ASan's allocator owns the heap,
# and the executable segfaults at once (gtest discovery fails the build of build-asan/).
if(NOT TUBEWALK_SANITIZE)
  tubewalk_add_test(tubewalk_runtime_alloc_tests
    SOURCES test_step_allocations.cpp
    LIBS tubewalk::runtime
    LABELS "runtime;quick")
endif()
# `tubewalk simulate` end to end (needs the CLI).
if(TUBEWALK_BUILD_APPS)
  tubewalk_add_test(tubewalk_runtime_cli_tests
    SOURCES test_cli_simulate.cpp
    LIBS tubewalk::core
    LABELS "runtime;apps;quick;asan-cli")
  add_dependencies(tubewalk_runtime_cli_tests tubewalk_cli)
endif()
# QP solver: random-QP KKT, float/double, status paths, shared benchmark family.
tubewalk_add_test(tubewalk_runtime_qp_tests
  SOURCES test_qp.cpp
  LIBS tubewalk::runtime tubewalk_qp_family_solvers tubewalk_qp_test_solvers nlohmann_json::nlohmann_json
  LABELS "runtime;quick")
# QP solver against Ipopt (independent solver) on the same 1000 random QPs.
tubewalk_add_test(tubewalk_runtime_qp_ipopt_tests
  SOURCES test_qp_ipopt.cpp
  LIBS tubewalk::runtime tubewalk_qp_test_solvers PkgConfig::IPOPT
  LABELS "runtime;quick")
# `tubewalk qp-dump` end to end: stored solution against the stored QP (KKT) and Ipopt.
if(TUBEWALK_BUILD_APPS)
  tubewalk_add_test(tubewalk_runtime_qp_dump_tests
    SOURCES test_qp_dump.cpp
    LIBS tubewalk::runtime PkgConfig::IPOPT nlohmann_json::nlohmann_json
    LABELS "runtime;apps;quick")
  add_dependencies(tubewalk_runtime_qp_dump_tests tubewalk_cli)
endif()
