fvg_add_benchmark(NAME calib_bench SOURCES pose_refinement_bench.cpp DEPS fvg_calib fvg_sim)
target_include_directories(calib_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
