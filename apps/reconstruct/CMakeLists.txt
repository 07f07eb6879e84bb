fvg_add_app(NAME fvg-reconstruct SOURCES main.cpp DEPS fvg_recon fvg_silhouette fvg_io opencv_imgproc)
# The exact-hull / voxel methods come from fvg_hull (see the dispatch in main.cpp).
if(TARGET fvg_hull)
  target_link_libraries(fvg-reconstruct PRIVATE fvg_hull)
  target_compile_definitions(fvg-reconstruct PRIVATE FVG_HAVE_HULL=1)
endif()
