# Exact polyhedral visual hull and voxel carving (SPEC stage 6). Heavy CGAL headers live in
# exactly two translation units: exact_hull_faces.cpp (2D arrangement, EPECK) and
# exact_hull_corefinement.cpp (PMP corefinement, the slow reference).
fvg_add_library(NAME fvg_hull
  SOURCES src/polygons.cpp src/exact_hull.cpp src/exact_hull_faces.cpp src/exact_hull_corefinement.cpp
          src/voxel_carving.cpp
  DEPS fvg_core fvg_io fvg_recon Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE_DEPS CGAL::CGAL TBB::tbb)
set_source_files_properties(src/exact_hull_corefinement.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
