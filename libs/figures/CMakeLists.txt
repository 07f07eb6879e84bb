# Figures for papers and reports: software projection of points/polylines/triangles through a
# fvg::Camera, line/scatter/histogram/bar plots, each drawn once into PNG (OpenCV) and SVG with
# its data as CSV; the HTML report writer and its interactive 3D view. The view uses three.js
# from Debian's libjs-three (MIT licence, /usr/share/doc/libjs-three/copyright), compiled into
# this library with the viewer script (resources/viewer3d.js) as string constants, so that a
# report is one file that works from file:// and an installed app needs no resource files.
set(FVG_THREE_DIR /usr/share/javascript/three CACHE PATH
    "three.js of Debian's libjs-three (three.min.js, examples/js/controls/OrbitControls.js)")
set(_three_files ${FVG_THREE_DIR}/three.min.js ${FVG_THREE_DIR}/examples/js/controls/OrbitControls.js)
foreach(_file IN LISTS _three_files)
  if(NOT EXISTS ${_file})
    message(FATAL_ERROR "fvg_figures: ${_file} not found: the report's 3D view needs three.js from the "
                        "Debian package libjs-three (apt-get install libjs-three, or scripts/install-deps.sh; "
                        "-DFVG_THREE_DIR=DIR for another copy of the same layout)")
  endif()
endforeach()
file(STRINGS ${FVG_THREE_DIR}/three.min.js _three_revision REGEX "REVISION=\"[0-9a-z.]+\"" LIMIT_COUNT 1)
string(REGEX MATCH "REVISION=\"([0-9a-z.]+)\"" _three_revision "${_three_revision}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "fvg_figures: ${FVG_THREE_DIR}/three.min.js has no REVISION=\"...\": not a three.js build")
endif()
set(FVG_THREE_VERSION r${CMAKE_MATCH_1})
set(_embedded_names ThreeJs OrbitControlsJs ViewerJs)
set(_embedded_files ${_three_files} ${CMAKE_CURRENT_SOURCE_DIR}/resources/viewer3d.js)
set(_embedded_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_assets.cpp)
add_custom_command(
  OUTPUT ${_embedded_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${_embedded_cpp} -DNAMESPACE=fvg::figures_detail
          "-DNAMES=${_embedded_names}" "-DFILES=${_embedded_files}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedTextFiles.cmake
  DEPENDS ${_embedded_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedTextFiles.cmake
  COMMENT "Embedding three.js ${FVG_THREE_VERSION} and the report viewer"
  VERBATIM)

fvg_add_library(NAME fvg_figures
  SOURCES src/canvas.cpp src/figure.cpp src/scene_figure.cpp src/plot.cpp src/scene3d.cpp src/html_report.cpp
          src/draw_util.cpp ${_embedded_cpp}
  DEPS fvg_core fvg_io opencv_core opencv_imgproc opencv_imgcodecs)
target_compile_definitions(fvg_figures PRIVATE FVG_THREE_VERSION="${FVG_THREE_VERSION}")
