tubewalk_add_module(planning
  SOURCES
    src/kinodynamic.cpp
    src/mission.cpp
    src/obstacles.cpp
    src/online_planner.cpp
    src/planner.cpp
    src/plot.cpp
    src/trajectory.cpp
    src/trajectory_optimizer.cpp
  PUBLIC_DEPS tubewalk::graph tubewalk::core Threads::Threads
  PRIVATE_DEPS PkgConfig::IPOPT tubewalk_ext_ompl yaml-cpp)
if(GNUPLOT_EXECUTABLE)
  target_compile_definitions(tubewalk_planning PRIVATE TUBEWALK_GNUPLOT="${GNUPLOT_EXECUTABLE}")
endif()
