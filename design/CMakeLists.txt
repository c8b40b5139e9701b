tubewalk_add_module(design
  SOURCES
    src/certificate.cpp
    src/csdp_backend.cpp
    src/design.cpp
    src/discretization_error.cpp
    src/jacobian_polytope.cpp
    src/lmi.cpp
    src/lmi_tube.cpp
    src/sdp.cpp
    src/sdp_sparse.cpp
    src/study.cpp
    src/envelope_study.cpp
    src/rci_bound.cpp
    src/lp_glpk.cpp
    src/moas.cpp
    src/plant_correction.cpp
    src/rpi.cpp
    src/set_lp.cpp
    src/tube_gains.cpp
    src/tube_sets.cpp
    src/verify.cpp
    src/vertex_lp.cpp
  PUBLIC_DEPS tubewalk::graph tubewalk::core
  PRIVATE_DEPS tubewalk_ext_glpk tubewalk_ext_csdp TBB::tbb yaml-cpp nlohmann_json::nlohmann_json)
