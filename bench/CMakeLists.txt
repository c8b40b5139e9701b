

# Planning: plan (OMPL) + refine (Ipopt) time of the two example missions.
add_executable(tubewalk_bench_planning bench_planning.cpp)
target_link_libraries(tubewalk_bench_planning PRIVATE tubewalk::planning benchmark::benchmark tubewalk_warnings)
target_compile_definitions(tubewalk_bench_planning PRIVATE TUBEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Online replanning latency (issue 18): warm vs cold, forward and obstacle missions.
add_executable(tubewalk_bench_replanning bench_replanning.cpp)
target_link_libraries(tubewalk_bench_replanning PRIVATE tubewalk::planning benchmark::benchmark tubewalk_warnings)
target_compile_definitions(tubewalk_bench_replanning PRIVATE TUBEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Design: time and SDP size for the forward problem, the 8-cell ring and a synthetic 64-node graph.
add_executable(tubewalk_bench_design bench_design.cpp)
target_link_libraries(tubewalk_bench_design PRIVATE tubewalk::design tubewalk::graph benchmark::benchmark
                      tubewalk_warnings)
target_compile_definitions(tubewalk_bench_design PRIVATE TUBEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Tube sets: computeTubeSets time for the forward problems (issue 17 targets: <= 0.5 s one node,
# <= 2 s three nodes; docs/performance.md).
add_executable(tubewalk_bench_sets bench_sets.cpp)
target_link_libraries(tubewalk_bench_sets PRIVATE tubewalk::design tubewalk::graph benchmark::benchmark TBB::tbb
                      tubewalk_warnings)
target_compile_definitions(tubewalk_bench_sets PRIVATE TUBEWALK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# QP solver: the callgrind counting driver of bench/qp_instructions.sh.
add_executable(tubewalk_bench_qp_callgrind bench_qp_callgrind.cpp)
target_link_libraries(tubewalk_bench_qp_callgrind PRIVATE tubewalk::runtime tubewalk_qp_family_solvers nlohmann_json::nlohmann_json
                      tubewalk_warnings)
target_compile_definitions(tubewalk_bench_qp_callgrind PRIVATE
                           TUBEWALK_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/bench/data")
# QP solver over the shared drone family (Google Benchmark: N, terminal, scalar, cold/warm).
add_executable(tubewalk_bench_qp bench_qp.cpp)
target_link_libraries(tubewalk_bench_qp PRIVATE tubewalk::runtime tubewalk_qp_family_solvers nlohmann_json::nlohmann_json
                      benchmark::benchmark tubewalk_warnings)
target_compile_definitions(tubewalk_bench_qp PRIVATE TUBEWALK_BENCH_DATA_DIR="${PROJECT_SOURCE_DIR}/bench/data")

# LMI (9) against the graph size: 8-, 16-, 32-, 64-cell pitch rings on their certifiable cells
# (issue 17; docs/performance.md).
add_executable(tubewalk_bench_lmi_rings bench_lmi_rings.cpp)
target_link_libraries(tubewalk_bench_lmi_rings PRIVATE tubewalk::design tubewalk::graph benchmark::benchmark
                      tubewalk_warnings)
