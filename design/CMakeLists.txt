tubewalk_add_module(design
  SOURCES
    src/lp_glpk.cpp
    src/moas.cpp
    src/rpi.cpp
    src/tube_sets.cpp
  PUBLIC_DEPS tubewalk::graph tubewalk::core
  PRIVATE_DEPS tubewalk_ext_glpk)
