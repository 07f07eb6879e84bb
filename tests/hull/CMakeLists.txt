fvg_add_test(NAME hull_test SOURCES exact_hull_test.cpp viewing_edges_test.cpp HEAVY_SOURCES polygons_test.cpp
             DEPS fvg_hull fvg_eval fvg_recon fvg_sim fvg_io opencv_core opencv_imgproc CGAL::CGAL)
