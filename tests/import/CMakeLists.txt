fvg_add_test(NAME import_test
  SOURCES npy_test.cpp import_synthetic_test.cpp import_real_test.cpp import_formats_test.cpp
  DEPS fvg_import fvg_io fvg_core opencv_core opencv_imgproc opencv_imgcodecs PkgConfig::LIBZIP)
# ImportApp.* runs the binary.
add_dependencies(import_test fvg-import)
