# The Reconstructor interface and the registry of reconstruction methods (sphere, sphere-paper,
# exact-hull, voxel), above fvg_recon and fvg_hull: what fvg-reconstruct, fvg-eval and fvg-run take
# their methods from. No CGAL header here (the hull's stay in fvg_hull's .cpp files).
fvg_add_library(NAME fvg_methods
  SOURCES src/registry.cpp src/sphere_compression_method.cpp src/exact_hull_method.cpp src/voxel_carving_method.cpp
          src/method_flags.cpp
  DEPS fvg_core fvg_io fvg_recon fvg_hull fvg_app Eigen3::Eigen opencv_core)
