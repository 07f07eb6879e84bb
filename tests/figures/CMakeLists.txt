fvg_add_test(NAME figures_test
  SOURCES figures_test.cpp
  DEPS fvg_figures fvg_io opencv_imgcodecs)
