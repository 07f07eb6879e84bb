// The results of fvg_recon as JSON (summary.json, fvg-run's and fvg-eval's outputs), one function per
// result type, apart from the algorithms that compute them.
#include "fvg/recon/multi_center.h"
#include "fvg/recon/silhouette_consistency.h"
#include "fvg/recon/sphere_setup.h"
#include "fvg/recon/surface_io.h"

namespace fvg {

Json SphereSetup::Times::ToJson() const {
  return {{"read_masks", read_masks},       {"masks", masks},
          {"hull_test", hull_test},         {"centroid_rays", centroid_rays},
          {"first_sphere", first_sphere},   {"deepest_point", deepest_point},
          {"center_sphere", center_sphere}};
}

Json CenterSummary::ToJson() const {
  return {{"center", {center.x(), center.y(), center.z()}},
          {"radius", radius},
          {"inside_distance_m", depth_m},
          {"rays", rays},
          {"surface_points", surface},
          {"hidden", hidden},
          {"lost", lost},
          {"duplicates", duplicates},
          {"main_points_covered", covered},
          {"iterations", compression.iterations},
          {"projections", compression.projections_tested},
          {"compression_ms", compression.time_ms}};
}

Json MultiCenterSummary::ToJson() const {
  Json list = Json::array();
  for (const auto& c : centers) list.push_back(c.ToJson());
  return {{"centers", list},
          {"points_total", points_total},
          {"points_fixed", points_fixed},
          {"points_lost", points_lost},
          {"lost_fraction", lost_fraction},
          {"points_lost_why",
           {{"never_entered_the_hull", lost_never_entered}, {"hidden_and_seen_by_no_centre", lost_hidden}}},
          {"main_rays", main_rays},
          {"classify_ms", classify_ms}};
}

Json ViewConsistency::ToJson() const {
  Json j = {{"name", name},
            {"mask_px", mask_px},
            {"others_hull_px", others_hull_px},
            {"covered_fraction", covered_fraction},
            {"missed_fraction", missed_fraction},
            {"carved_fraction", carved_fraction},
            {"carved_px", carved_px},
            {"carved_depth_px", carved_depth_px},
            {"voxel_footprint_px", footprint_px},
            {"suspect_depth_px", suspect_depth_px},
            {"suspect", suspect}};
  if (carved_px > 0) j["carved_centroid"] = {carved_centroid.x(), carved_centroid.y()};
  if (suspect) j["reason"] = reason;
  return j;
}

Json SilhouetteConsistency::ToJson() const {
  Json views_json = Json::array();
  for (const auto& v : views) views_json.push_back(v.ToJson());
  Json suspect_names = Json::array();
  for (std::size_t s : suspects) suspect_names.push_back(views[s].name);
  return {{"views", views_json},
          {"suspect_views", suspect_names},
          {"voxel_m", voxel_m},
          {"voxels", {nx, ny, nz}},
          {"hull_voxels", hull_voxels},
          {"median_carved_fraction", median_carved_fraction},
          {"time_ms", time_ms},
          {"message", message}};
}

Json HoleResolution::ToJson(const std::vector<std::string>& names) const {
  Json views = Json::array();
  for (std::size_t v = 0; v < holes_kept.size(); ++v)
    views.push_back({{"name", v < names.size() ? names[v] : "view " + std::to_string(v)},
                     {"holes_kept", holes_kept[v]},
                     {"holes_filled", holes_filled[v]}});
  return {{"views", views}, {"time_ms", time_ms}};
}

Json SurfaceMeshSummary::ToJson() const {
  return {{"vertices", vertices},         {"faces", faces},           {"closed", closed},
          {"holes", holes},               {"boundary_edges", boundary_edges},
          {"points_not_fixed", points_not_fixed}};
}

}  // namespace fvg
