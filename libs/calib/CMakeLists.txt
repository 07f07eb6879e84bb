# Camera pose refinement (stage 4). Ceres lives only in src/bundle_adjustment.cpp,
# OpenCV feature code in src/features.cpp and src/tracks.cpp (masks, ECC re-location); the
# public headers are Eigen/std (+ cv::Mat). Views, pairs and tracks run in parallel on TBB.
fvg_add_library(NAME fvg_calib
  SOURCES src/features.cpp src/refine_dataset.cpp src/calib_json.cpp
  HEAVY_SOURCES src/tracks.cpp src/bundle_adjustment.cpp src/pose_refinement.cpp src/pose_errors.cpp
  DEPS fvg_core fvg_io opencv_core
  PRIVATE_DEPS TBB::tbb Ceres::ceres opencv_imgproc opencv_features2d opencv_calib3d opencv_flann opencv_video)
