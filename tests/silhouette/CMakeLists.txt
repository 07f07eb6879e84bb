fvg_add_test(NAME silhouette_test SOURCES silhouette_test.cpp DEPS fvg_silhouette fvg_io opencv_imgproc)
