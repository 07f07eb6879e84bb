# End to end: detection and centring, reconstruction || planning on two threads, fvg-run's
# outputs, the paper's figures and the report.
fvg_add_library(NAME fvg_pipeline
  SOURCES src/centering.cpp src/concurrent.cpp src/pipeline.cpp src/outputs.cpp src/paper_figures.cpp
  DEPS fvg_core fvg_io fvg_figures fvg_silhouette fvg_recon fvg_methods fvg_sim fvg_grasp fvg_hand fvg_calib fvg_eval
       Threads::Threads opencv_core opencv_imgproc)
