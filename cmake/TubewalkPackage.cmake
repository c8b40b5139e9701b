include(CMakePackageConfigHelpers)
set(TUBEWALK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tubewalk)
install(EXPORT tubewalkTargets NAMESPACE tubewalk:: DESTINATION ${TUBEWALK_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tubewalkConfig.cmake.in
  ${PROJECT_BINARY_DIR}/tubewalkConfig.cmake INSTALL_DESTINATION ${TUBEWALK_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/tubewalkConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/tubewalkConfig.cmake ${PROJECT_BINARY_DIR}/tubewalkConfigVersion.cmake
  DESTINATION ${TUBEWALK_CMAKE_DIR})
