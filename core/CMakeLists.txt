carenav_module(core
  SOURCES src/footprint.cpp src/validation.cpp
  PUBLIC_DEPS Eigen3::Eigen)
