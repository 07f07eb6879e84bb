fvg_add_benchmark(NAME recon_bench
  SOURCES recon_bench.cpp
  DEPS fvg_recon fvg_io opencv_imgproc TBB::tbb)
target_include_directories(recon_bench PRIVATE ${CMAKE_SOURCE_DIR}/tests/recon)
