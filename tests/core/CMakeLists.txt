fvg_add_test(NAME core_test SOURCES camera_test.cpp rigid3_test.cpp fs_json_test.cpp output_folder_test.cpp limits_test.cpp progress_test.cpp
             demand_test.cpp memory_test.cpp
  DEPS fvg_core opencv_core opencv_calib3d)
