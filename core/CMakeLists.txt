tubewalk_add_module(core
  SOURCES
    src/budget.cpp
    src/crazyflie.cpp
    src/design_artifact.cpp
    src/discretization.cpp
    src/error.cpp
    src/expression.cpp
    src/expression_model.cpp
    src/hash.cpp
    src/input_file.cpp
    src/interval.cpp
    src/jacobian_correction.cpp
    src/model.cpp
    src/model_registry.cpp
    src/output_dir.cpp
    src/pendulum.cpp
    src/reference.cpp
    src/reference_track.cpp
    src/sets.cpp
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
