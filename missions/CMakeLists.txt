# The mission pipeline a user runs (prepare: design or reuse + plan; fly; Monte-Carlo; horizon
# study; statistics, reports and plots), shared by the `tubewalk` command line and the Python module.
tubewalk_add_module(missions
  SOURCES
    src/mission_run.cpp
    src/horizon_study.cpp
    src/gnuplot.cpp
  PUBLIC_DEPS tubewalk::design tubewalk::planning tubewalk::runtime tubewalk::graph tubewalk::core
  PRIVATE_DEPS TBB::tbb yaml-cpp nlohmann_json::nlohmann_json)
