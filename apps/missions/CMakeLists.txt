# Mission pipeline of the CLI (design → plan → fly → report), shared by `tubewalk mission`,
# `tubewalk montecarlo` and the horizon study. Not installed.
add_library(tubewalk_missions STATIC mission_run.cpp horizon_study.cpp gnuplot.cpp)
target_include_directories(tubewalk_missions PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(tubewalk_missions
  PUBLIC tubewalk::design tubewalk::planning tubewalk::runtime tubewalk::graph tubewalk::core
  PRIVATE TBB::tbb yaml-cpp nlohmann_json::nlohmann_json tubewalk_warnings)
