# Exact polyhedral visual hull and voxel carving. Heavy CGAL headers: exact_hull_faces.cpp (2D
# arrangement, EPECK), exact_hull_corefinement.cpp (PMP corefinement), polygons.cpp and
# face_triangulation.cpp (EPICK constrained triangulations); the viewing-edge algorithm uses
# only CGAL's interval and Mpzf number types.
fvg_add_library(NAME fvg_hull
  SOURCES src/exact_hull.cpp src/hull_input.cpp src/voxel_carving.cpp src/hull_json.cpp
  HEAVY_SOURCES src/polygons.cpp src/exact_hull_faces.cpp src/exact_hull_faces_points.cpp src/exact_hull_faces_problem.cpp
          src/exact_hull_corefinement.cpp src/exact_hull_edges.cpp src/plane_predicates.cpp src/face_triangulation.cpp
  DEPS fvg_core fvg_io fvg_recon Eigen3::Eigen opencv_core opencv_imgproc
  PRIVATE_DEPS CGAL::CGAL TBB::tbb)
set_source_files_properties(src/exact_hull_corefinement.cpp PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized")
