# normals_pcl.cpp is the only file with PCL headers; wrench_qhull.cpp the only one with qhull.
fvg_add_library(NAME fvg_grasp
  SOURCES src/quality.cpp src/wrench_qhull.cpp src/criteria.cpp src/collision.cpp
          src/neighbour_search.cpp src/planner.cpp src/synthetic.cpp src/trajectory.cpp src/global_search.cpp
          src/ground_truth.cpp src/plan_surface.cpp src/grasp_json.cpp
  HEAVY_SOURCES src/normals_pcl.cpp
  DEPS fvg_hand fvg_core fvg_io fvg_recon Eigen3::Eigen
  PRIVATE_DEPS ${PCL_LIBRARIES} ${QHULL_R_LIB})
target_include_directories(fvg_grasp PRIVATE ${PCL_INCLUDE_DIRS} ${QHULL_INCLUDE_DIR})
