fvg_add_library(NAME fvg_recon
  SOURCES src/visual_hull_test.cpp src/sphere_grid.cpp src/center.cpp src/sphere_compression.cpp
          src/paper_compression.cpp src/fast_compression.cpp src/polar_table.cpp
          src/surface_io.cpp src/sphere_setup.cpp src/coarse_carve.cpp src/multi_center.cpp
          src/silhouette_consistency.cpp src/dataset_silhouettes.cpp src/recon_json.cpp src/signed_field.cpp
  DEPS fvg_core fvg_io fvg_silhouette Eigen3::Eigen TBB::tbb opencv_core opencv_imgproc opencv_calib3d)
# The fast mode's per-block loops and the polar tables' (sqrt, selects between compared values)
# vectorise only without math errno and floating-point trapping; these files read neither errno
# nor FP exceptions, and both flags leave every result bit-identical.
set_source_files_properties(src/fast_compression.cpp src/polar_table.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# FVG_SIMD_CLONES (top-level CMakeLists.txt): which CPU builds target_clones adds (polar_table.h).
if(FVG_SIMD_CLONES STREQUAL "v3")
  set_source_files_properties(src/fast_compression.cpp src/polar_table.cpp PROPERTIES COMPILE_DEFINITIONS FVG_SIMD_CLONES_NO_V4)
elseif(FVG_SIMD_CLONES STREQUAL "none")
  set_source_files_properties(src/fast_compression.cpp src/polar_table.cpp PROPERTIES COMPILE_DEFINITIONS FVG_SIMD_CLONES_NONE)
endif()
