fvg_add_app(NAME fvg-reconstruct SOURCES main.cpp DEPS fvg_methods fvg_recon fvg_silhouette fvg_io opencv_imgproc)
