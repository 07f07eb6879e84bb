fvg_add_library(NAME fvg_sim
  SOURCES src/objects.cpp src/stations.cpp src/scene.cpp src/noise.cpp src/render_dataset.cpp src/sim_json.cpp
  HEAVY_SOURCES src/renderer.cpp
  DEPS fvg_core fvg_io opencv_core
  PRIVATE_DEPS CGAL::CGAL TBB::tbb opencv_imgproc)
