fvg_add_test(NAME figures_test
  SOURCES figures_test.cpp
  DEPS fvg_figures fvg_io opencv_imgcodecs)
# report.html in headless chromium (tests/support/headless_browser.h); about 15 s.
fvg_add_test(NAME report_browser_test
  SOURCES report_browser_test.cpp
  DEPS fvg_figures fvg_io opencv_imgcodecs)
