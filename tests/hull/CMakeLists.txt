fvg_add_test(NAME hull_test SOURCES exact_hull_test.cpp polygons_test.cpp DEPS fvg_hull opencv_core opencv_imgproc CGAL::CGAL)
