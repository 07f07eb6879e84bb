#pragma once
// Text compiled into fvg_figures at build time (cmake/EmbedTextFiles.cmake; internal): three.js
// from Debian's libjs-three, unmodified, and the report's 3D viewer (resources/viewer3d.js).
#include <string_view>

namespace fvg::figures_detail {

std::string_view ThreeJs();          // three.min.js (UMD build: defines the global THREE)
std::string_view OrbitControlsJs();  // examples/js/controls/OrbitControls.js (adds THREE.OrbitControls)
std::string_view ViewerJs();         // the viewer: builds the views of a report

}  // namespace fvg::figures_detail
