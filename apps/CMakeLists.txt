# The `tubewalk` command line: one file per subcommand, each with a register function declared in
# commands.hpp.
option(TUBEWALK_MISSIONS_WIP "temporary: build the mission commands" OFF)
if(TUBEWALK_MISSIONS_WIP)
  add_subdirectory(missions)
endif()

add_executable(tubewalk_cli
  main.cpp
  cmd_plan.cpp
  cmd_simulate.cpp
  cmd_graph.cpp
  cmd_sets.cpp
  cmd_design.cpp
  cmd_study.cpp
)
set_target_properties(tubewalk_cli PROPERTIES OUTPUT_NAME tubewalk)
target_compile_definitions(tubewalk_cli PRIVATE TUBEWALK_VERSION="${PROJECT_VERSION}")
target_include_directories(tubewalk_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tubewalk_cli PRIVATE tubewalk::tubewalk CLI11::CLI11 nlohmann_json::nlohmann_json
                      tubewalk_warnings)
if(TUBEWALK_MISSIONS_WIP)
  target_sources(tubewalk_cli PRIVATE cmd_mission.cpp)
  target_link_libraries(tubewalk_cli PRIVATE tubewalk_missions)
  target_compile_definitions(tubewalk_cli PRIVATE TUBEWALK_HAVE_MISSIONS=1)
endif()
install(TARGETS tubewalk_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
