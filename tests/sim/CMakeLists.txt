fvg_add_test(NAME sim_test
  SOURCES objects_test.cpp stations_test.cpp renderer_test.cpp dataset_test.cpp
  DEPS fvg_sim fvg_io opencv_imgproc)
# The app test runs bin/fvg-render (skips when it is not built).
if(TARGET fvg-render)
  add_dependencies(sim_test fvg-render)
endif()
