fvg_add_library(NAME fvg_import
  SOURCES src/import.cpp src/text.cpp src/npy.cpp src/middlebury.cpp src/dtu.cpp src/nerf.cpp
          src/colmap.cpp src/pmatrices.cpp src/import_json.cpp
  DEPS fvg_io fvg_core
  PRIVATE_DEPS PkgConfig::LIBZIP TBB::tbb opencv_core opencv_imgproc opencv_imgcodecs)
