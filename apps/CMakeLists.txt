# The `tubewalk` command line: one file per subcommand, each with a register function declared in
# commands.hpp. The mission pipeline behind `mission`, `montecarlo` and the horizon study is the
# missions module (missions/).

add_executable(tubewalk_cli
  main.cpp
  cmd_plan.cpp
  cmd_simulate.cpp
  cmd_qpdump.cpp
  cmd_graph.cpp
  cmd_sets.cpp
  cmd_design.cpp
  cmd_study.cpp
  cmd_mission.cpp
  cmd_export.cpp
  cmd_check.cpp
)
set_target_properties(tubewalk_cli PROPERTIES OUTPUT_NAME tubewalk)
target_compile_definitions(tubewalk_cli PRIVATE TUBEWALK_VERSION="${PROJECT_VERSION}")
target_include_directories(tubewalk_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tubewalk_cli PRIVATE tubewalk::tubewalk CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp
                      tubewalk_warnings)
install(TARGETS tubewalk_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
