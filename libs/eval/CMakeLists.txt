# Accuracy measures and the method comparison behind fvg-eval. CGAL's AABB tree and kd-tree
# live only in metrics.cpp.
fvg_add_library(NAME fvg_eval
  SOURCES src/evaluation.cpp src/report.cpp src/grasp_truth.cpp
  HEAVY_SOURCES src/metrics.cpp
  DEPS fvg_core fvg_io fvg_recon fvg_hull fvg_methods fvg_grasp fvg_hand fvg_figures Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE_DEPS CGAL::CGAL)
