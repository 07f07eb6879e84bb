fvg_add_library(NAME fvg_io
  SOURCES src/dataset.cpp src/image_io.cpp
  HEAVY_SOURCES src/mesh_io.cpp
  DEPS fvg_core opencv_core opencv_imgcodecs
  PRIVATE_DEPS CGAL::CGAL)
