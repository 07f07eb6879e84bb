# Figures for papers and reports: software projection of points/polylines through a fvg::Camera,
# line/scatter/bar plots and a small HTML report writer. OpenCV drawing only.
fvg_add_library(NAME fvg_figures
  SOURCES src/scene_figure.cpp src/plot.cpp src/html_report.cpp src/draw_util.cpp
  DEPS fvg_core fvg_io opencv_core opencv_imgproc)
