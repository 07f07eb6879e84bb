fvg_add_test(NAME calib_test
  SOURCES pose_refinement_test.cpp image_refinement_test.cpp app_test.cpp hand_eye_keypoint_test.cpp
          uncertainty_test.cpp matching_test.cpp
  DEPS fvg_calib fvg_io fvg_sim opencv_imgproc opencv_imgcodecs)
if(TARGET fvg-refine-poses)
  add_dependencies(calib_test fvg-refine-poses)  # app_test.cpp runs it
endif()
