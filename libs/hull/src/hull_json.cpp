#include "fvg/hull/hull_json.h"

namespace fvg {

Json ToJson(const ExactHullSummary& s) {
  return {{"algorithm", ToString(s.algorithm)},
          {"hull_time_ms", s.time_ms},
          {"polygon_edges", s.polygon_edges},
          {"volume", s.volume},
          {"area", s.area},
          {"closed", s.Ok()},
          {"candidate_faces", s.cone_faces},
          {"faces_on_hull", s.faces_on_hull},
          {"segments", s.segments},
          {"viewing_edges", s.viewing_edges},
          {"traced_edges", s.traced_edges},
          {"perturbed_predicates", s.perturbed_predicates},
          {"open_edges", s.open_edges}};
}

Json ToJson(const VoxelCarvingSummary& s) {
  return {{"voxel_size", s.voxel_size}, {"grid", {s.nx, s.ny, s.nz}}, {"occupied", s.occupied},
          {"carve_ms", s.time_ms},      {"volume", s.mesh_volume},    {"closed", s.closed}};
}

}  // namespace fvg
