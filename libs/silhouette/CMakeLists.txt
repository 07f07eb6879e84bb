fvg_add_library(NAME fvg_silhouette
  SOURCES src/silhouette.cpp
  DEPS fvg_core Eigen3::Eigen opencv_core opencv_imgproc)
