# EvalReport.* opens the report in headless chromium (tests/support/headless_browser.h).
fvg_add_test(NAME eval_test SOURCES metrics_test.cpp method_registry_test.cpp DEPS fvg_eval fvg_hull fvg_grasp opencv_core opencv_imgcodecs)
