tubewalk_add_module(planning
  SOURCES
    src/kinodynamic.cpp
    src/obstacles.cpp
    src/trajectory.cpp
    src/trajectory_optimizer.cpp
  PUBLIC_DEPS tubewalk::graph tubewalk::core
  PRIVATE_DEPS PkgConfig::IPOPT tubewalk_ext_ompl yaml-cpp)
