fvg_add_benchmark(NAME calib_bench SOURCES pose_refinement_bench.cpp DEPS fvg_calib)
target_include_directories(calib_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
# Measurement tool (not a benchmark): voxel-carved hull accuracy against the ground-truth mesh,
# for scripts/measure_pose_refinement.sh. Plain main; lives here to stay out of the apps.
add_executable(calib_hull_accuracy hull_accuracy.cpp)
target_link_libraries(calib_hull_accuracy PRIVATE fvg_io opencv_flann opencv_core)
set_target_properties(calib_hull_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
