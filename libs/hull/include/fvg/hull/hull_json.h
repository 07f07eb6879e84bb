#pragma once
// The exact hull's and voxel carving's summaries as JSON, in one place (the "details" of the
// exact-hull and voxel methods in summary.json and eval's results).
#include "fvg/core/json.h"
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/voxel_carving.h"

namespace fvg {

// algorithm, hull_time_ms, polygon_edges, volume, area, closed (Ok()), candidate_faces,
// faces_on_hull, segments, viewing_edges, traced_edges, perturbed_predicates, open_edges.
Json ToJson(const ExactHullSummary& summary);
// voxel_size, grid [nx, ny, nz], occupied, carve_ms, volume (of the mesh), closed.
Json ToJson(const VoxelCarvingSummary& summary);

}  // namespace fvg
