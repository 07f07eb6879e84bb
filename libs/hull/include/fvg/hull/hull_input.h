#pragma once
// The exact hull's input -- silhouette polygons, cameras, bounding box -- as a JSON file, to
// reproduce a hull outside the pipeline or to hand exactly the same polygons to another tool
// (scripts/compare_epvh.sh). Format ("fvg-exact-hull-input", version 1):
//   {"format": "fvg-exact-hull-input", "version": 1,
//    "box": {"min": [x, y, z], "max": [x, y, z]},
//    "views": [{"width": w, "height": h, "fx": .., "fy": .., "cx": .., "cy": ..,
//               "cam_from_world": {"rotation_wxyz": [..], "translation": [..]},
//               "projection": [[4 numbers], [4], [4]],   // K [R | t], pixels (redundant, for other tools)
//               "inverted": false, "touches_border": true,
//               "polygons": [{"hole": false, "points": [[x, y], ...]}, ...]}, ...]}
// Numbers are written with 17 significant digits (they read back to the same doubles).
#include <filesystem>
#include <vector>

#include "fvg/hull/exact_hull.h"

namespace fvg {

struct ExactHullInput {
  std::vector<ViewPolygons> views;
  AxisBox box;
};

// Writes atomically; throws fvg::Error when the file cannot be written.
void WriteExactHullInput(const std::filesystem::path& path, const std::vector<ViewPolygons>& views, const AxisBox& box);
// Throws fvg::Error naming the file and the field when it is not such a file.
ExactHullInput ReadExactHullInput(const std::filesystem::path& path);

}  // namespace fvg
