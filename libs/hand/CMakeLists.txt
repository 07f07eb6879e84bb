fvg_add_library(NAME fvg_hand
  SOURCES src/hand.cpp src/kinematics.cpp
  DEPS fvg_core Eigen3::Eigen nlohmann_json::nlohmann_json)
