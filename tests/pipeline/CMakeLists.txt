# One binary so that scripts/tsan.sh builds and runs a single target.
fvg_add_test(NAME pipeline_test
  SOURCES centering_test.cpp concurrent_test.cpp end_to_end_test.cpp
  DEPS fvg_pipeline)
# fvg-run's report.html in headless chromium (tests/support/headless_browser.h).
fvg_add_test(NAME run_report_browser_test
  SOURCES run_report_browser_test.cpp
  DEPS fvg_pipeline fvg_io opencv_imgcodecs)
