# Every third-party dependency, found once, wrapped in an imported target where Debian's package
# has none (see ../shared/DEPENDENCIES.md and docs/decisions.md).
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)
find_package(yaml-cpp 0.7 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(spdlog REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
find_package(LAPACK REQUIRED)

# Ipopt 3.11 (coinor-libipopt-dev): pkg-config target, adds -DHAVE_CSTDDEF.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

# OMPL 1.5 has no imported target: wrap its variables, includes as SYSTEM.
find_package(ompl REQUIRED)
if(NOT TARGET tubewalk_ext_ompl)
  add_library(tubewalk_ext_ompl INTERFACE IMPORTED GLOBAL)
  target_include_directories(tubewalk_ext_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(tubewalk_ext_ompl INTERFACE ${OMPL_LIBRARIES} Boost::headers)
endif()

# CSDP 6.2 (libsdp-dev).
find_path(CSDP_INCLUDE_DIR csdp/declarations.h REQUIRED)
find_library(CSDP_LIBRARY sdp REQUIRED)
if(NOT TARGET tubewalk_ext_csdp)
  add_library(tubewalk_ext_csdp INTERFACE IMPORTED GLOBAL)
  target_include_directories(tubewalk_ext_csdp SYSTEM INTERFACE ${CSDP_INCLUDE_DIR} ${CSDP_INCLUDE_DIR}/csdp)
  target_compile_definitions(tubewalk_ext_csdp INTERFACE NOSHORTS)
  target_link_libraries(tubewalk_ext_csdp INTERFACE ${CSDP_LIBRARY} LAPACK::LAPACK m)
endif()

# GLPK (libglpk-dev): LP backend of the tube sets.
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
if(NOT TARGET tubewalk_ext_glpk)
  add_library(tubewalk_ext_glpk INTERFACE IMPORTED GLOBAL)
  target_include_directories(tubewalk_ext_glpk SYSTEM INTERFACE ${GLPK_INCLUDE_DIR})
  target_link_libraries(tubewalk_ext_glpk INTERFACE ${GLPK_LIBRARY})
endif()

# cddlib: H<->V conversion for plots and tests only.
pkg_check_modules(CDD REQUIRED IMPORTED_TARGET cddlib)

if(TUBEWALK_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(TUBEWALK_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()

find_program(GNUPLOT_EXECUTABLE gnuplot)
