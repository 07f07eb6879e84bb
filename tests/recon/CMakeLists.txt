fvg_add_test(NAME recon_test
  SOURCES sphere_grid_test.cpp visual_hull_test_test.cpp center_test.cpp sphere_compression_test.cpp
          surface_io_test.cpp middlebury_test.cpp apps_test.cpp multi_center_test.cpp consistency_test.cpp
          signed_field_test.cpp
  DEPS fvg_recon fvg_silhouette fvg_io opencv_imgproc)
# signed_field_test.cpp checks the hull test's internal fields against the dense reference.
target_include_directories(recon_test PRIVATE ${CMAKE_SOURCE_DIR}/libs/recon/src)
# apps_test.cpp runs the apps (it skips when they are absent); build them with the test.
if(TARGET fvg-reconstruct AND TARGET fvg-silhouettes)
  add_dependencies(recon_test fvg-reconstruct fvg-silhouettes)
endif()
