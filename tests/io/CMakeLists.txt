fvg_add_test(NAME io_test SOURCES dataset_test.cpp mesh_io_test.cpp image_io_test.cpp
  DEPS fvg_io opencv_imgproc)
