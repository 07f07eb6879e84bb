#include "outputs.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/provenance.h"
#include "fvg/figures/html_report.h"
#include "fvg/figures/scene3d.h"
#include "fvg/figures/scene_figure.h"
#include "fvg/grasp/grasp_json.h"
#include "fvg/io/image_io.h"
#include "fvg/pipeline/paper_figures.h"
#include "fvg/recon/surface_io.h"

namespace fvg {

namespace fs = std::filesystem;

void FixedSurfacePoints(const SurfaceSnapshot& surface, std::vector<Eigen::Vector3d>* points,
                        std::vector<Eigen::Vector3d>* normals) {
  const bool with_normals = surface.normals.size() == surface.positions.size();
  for (std::size_t i = 0; i < surface.positions.size(); ++i) {
    if (surface.states[i] != PointState::kFixed) continue;
    points->push_back(surface.positions[i]);
    if (with_normals) normals->push_back(surface.normals[i]);
  }
}

void WriteSilhouetteDataset(const Dataset& input, const std::vector<Silhouette>& silhouettes,
                            const fs::path& dir) {
  Require(silhouettes.size() == input.views.size(), "silhouettes: one per view expected");
  EnsureDirectory(dir / "masks");
  Dataset out = input;
  out.root = dir;
  Json views = Json::array();
  // The folder is a dataset of its own: images and mesh are linked in (or copied), so it stays
  // whole when moved and references nothing outside itself.
  for (std::size_t i = 0; i < out.views.size(); ++i) {
    auto& view = out.views[i];
    view.image = "images/" + view.name + fs::path(input.views[i].image).extension().string();
    LinkOrCopyFile(input.ImagePath(i), dir / view.image);
    view.mask = "masks/" + view.name + ".png";
    WriteImageAtomic(dir / view.mask, silhouettes[i].mask);
    views.push_back({{"name", view.name},
                     {"mask", view.mask},
                     {"centroid", ToJson(silhouettes[i].centroid)},
                     {"area_px", silhouettes[i].area_px},
                     {"touches_border", silhouettes[i].touches_border}});
  }
  std::error_code ec;
  if (!input.ground_truth_mesh.empty() && fs::exists(input.GroundTruthMeshPath(), ec)) {
    out.ground_truth_mesh = fs::path(input.ground_truth_mesh).filename().string();
    LinkOrCopyFile(input.GroundTruthMeshPath(), dir / out.ground_truth_mesh);
  } else {
    out.ground_truth_mesh.clear();
  }
  WriteDatasetJson(out);
  WriteJsonFile(dir / "summary.json", WithProvenance({{"app", "fvg-run/silhouettes"}, {"views", views}}));
}

void WriteRunOutputs(const PipelineResult& result, const PipelineOptions& options, const fs::path& dir) {
  const auto& run = result.run;
  Require(run.stats.final_snapshot != nullptr, "no final surface to write");
  WriteSurfacePly(dir / "surface.ply", *run.stats.final_snapshot);
  WriteSurfaceMeshPly(dir / "surface_mesh.ply", *run.stats.final_snapshot);
  Json grasp = PlannerResultToJson(run.planner, result.hand, options.planner);
  if (result.grasp_truth) grasp["ground_truth"] = GroundTruthToJson(*result.grasp_truth);
  WriteJsonFile(dir / "grasp.json", grasp);
  WriteTrajectories(dir, run.trajectories, options.trajectories);
  if (result.centering) WriteJsonFile(dir / "centring.json", result.centering->ToJson());
}

namespace {

std::string Fixed(double v, int precision) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(precision) << v;
  return s.str();
}

// A few views with the silhouette contour and centroid drawn over the image.
void WriteSilhouettesFigure(const fs::path& path, const PipelineResult& result) {
  const Dataset& ds = result.dataset;
  std::vector<cv::Mat> tiles;
  std::vector<std::string> captions;
  const std::size_t n = ds.views.size();
  const std::size_t shown = std::min<std::size_t>(n, 6);
  for (std::size_t k = 0; k < shown; ++k) {
    const std::size_t i = shown > 1 ? k * (n - 1) / (shown - 1) : 0;
    cv::Mat image = ReadViewImage(ds, i).clone();
    const Silhouette& s = result.silhouettes[i];
    for (const auto& c : s.contours) {
      std::vector<cv::Point> pts;
      for (const auto& p : c.points) pts.emplace_back(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
      const int thickness = std::max(1, image.cols / 320);
      cv::polylines(image, pts, true, c.is_hole ? colors::kOrange : colors::kGreen, thickness, cv::LINE_AA);
    }
    const cv::Point centroid(static_cast<int>(std::lround(s.centroid.x())), static_cast<int>(std::lround(s.centroid.y())));
    const int r = std::max(4, image.cols / 80);
    cv::drawMarker(image, centroid, colors::kRed, cv::MARKER_CROSS, 3 * r, std::max(1, r / 3), cv::LINE_AA);
    const double scale = 320.0 / image.cols;
    cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
    tiles.push_back(image);
    captions.push_back(ds.views[i].name + " (" + Fixed(s.area_px, 0) + " px)");
  }
  if (tiles.empty()) return;
  WriteImageAtomic(path, TileImages(tiles, captions, 3, "silhouettes (green: outer contour, orange: holes, red: centroid)"));
}

}  // namespace

void WriteRunFigures(PipelineResult* result, const PipelineOptions& options, const fs::path& dir) {
  EnsureDirectory(dir / "figures");
  const int w = options.figure_width, h = options.figure_height;
  const auto& run = result->run;
  const SurfaceSnapshot& final_surface = *run.stats.final_snapshot;
  std::vector<Eigen::Vector3d> surface_points, surface_normals;
  FixedSurfacePoints(final_surface, &surface_points, &surface_normals);
  auto add = [&](const std::string& name) { result->figures.push_back("figures/" + name); };

  WriteSilhouettesFigure(dir / "figures/silhouettes.png", *result);
  add("silhouettes.png");

  WriteStationsFigure(dir / "figures/stations.png", result->cameras, result->center, surface_points, surface_normals,
                      "camera stations (n = " + std::to_string(result->cameras.size()) + ") around the object",
                      w, h);
  add("stations.png");

  const Camera steps_view = OrbitCamera(result->sphere.center, result->sphere.radius, -60.0, 25.0, 480, 360);
  WriteReconstructionStepsFigure(dir / "figures/reconstruction_steps.png", run.stats.snapshots, steps_view, 6,
                                 "sphere compression, ns = " + std::to_string(final_surface.positions.size()) +
                                     " (" + run.reconstruction.method + ")");
  add("reconstruction_steps.png");

  const SceneExtent extent = ExtentOf(final_surface);
  WriteGraspFigure(dir / "figures/grasp.png", final_surface, run.planner, run.finger_paths,
                   OrbitCamera(extent.center, extent.radius * 1.1, -60.0, 30.0, w, h),
                   "final grasp and finger trajectories");
  add("grasp.png");
  WriteGraspFigure(dir / "figures/grasp_top.png", final_surface, run.planner, run.finger_paths,
                   OrbitCamera(extent.center, extent.radius * 1.1, -90.0, 90.0, w, h),
                   "final grasp, seen from the top");
  add("grasp_top.png");

  WriteIndicesFigure(dir / "figures/indices.png", run.planner, options.planner.max_cei_deg,
                     options.planner.max_eegi_deg);
  add("indices.png");

  if (result->centering) {
    WriteCentringFigure(dir / "figures/centring.png", *result->centering);
    add("centring.png");
  }
  std::vector<std::string> names;
  std::vector<double> ms;
  for (const auto& s : result->stages) {
    names.push_back(s.stage);
    ms.push_back(s.ms);
  }
  WriteStageTimesFigure(dir / "figures/stage_times.png", names, ms, "wall time per stage (ms)");
  add("stage_times.png");
}

Json CompareRuns(const PlanningRun& a, const PlanningRun& b) {
  const auto& ga = a.planner.grasp.geometry;
  const auto& gb = b.planner.grasp.geometry;
  const double ea = a.planner.grasp.wrench.epsilon_l1, eb = b.planner.grasp.wrench.epsilon_l1;
  return {{"modes", {ToString(a.mode), ToString(b.mode)}},
          {"time_to_final_grasp_ms", {a.stats.time_to_final_grasp_ms, b.stats.time_to_final_grasp_ms}},
          {"wall_ms", {a.stats.wall_ms, b.stats.wall_ms}},
          {"planner_updates", {a.stats.planner_updates, b.stats.planner_updates}},
          {"snapshots_published", {a.stats.snapshots_published, b.stats.snapshots_published}},
          {"cei_deg", {ga.cei_deg, gb.cei_deg}},
          {"eegi_deg", {ga.eegi_deg, gb.eegi_deg}},
          {"prism_area", {ga.prism_area, gb.prism_area}},
          {"epsilon_l1", {ea, eb}},
          {"status", {ToString(a.planner.status), ToString(b.planner.status)}},
          {"abs_difference",
           {{"cei_deg", std::abs(ga.cei_deg - gb.cei_deg)},
            {"eegi_deg", std::abs(ga.eegi_deg - gb.eegi_deg)},
            {"prism_area", std::abs(ga.prism_area - gb.prism_area)},
            {"prism_area_relative", gb.prism_area > 0 ? std::abs(ga.prism_area - gb.prism_area) / gb.prism_area : 0.0},
            {"epsilon_l1", std::abs(ea - eb)}}},
          {"same_contacts", a.planner.grasp.indices() == b.planner.grasp.indices()}};
}

Json ReconstructionAccuracy::ToJson() const {
  auto mm = [](const DistanceStats& d) {
    return Json{{"count", d.count},          {"mean", 1e3 * d.mean}, {"median", 1e3 * d.median},
                {"p95", 1e3 * d.p95},        {"max", 1e3 * d.max},   {"rms", 1e3 * d.rms}};
  };
  Json fscore = Json::array();
  for (const AtDistance& at : at_distance)
    fscore.push_back({{"tau_mm", 1e3 * at.tau_m}, {"precision", at.precision}, {"recall", at.recall}, {"fscore", at.fscore}});
  return {{"truth", truth},
          {"points", points},
          {"surface_to_truth_mm", mm(comparison.result_to_truth)},
          {"truth_to_surface_mm", mm(comparison.truth_to_result)},
          {"chamfer_mm", 1e3 * comparison.chamfer},
          {"hausdorff_mm", 1e3 * comparison.hausdorff},
          {"normal_error_mean_deg", comparison.normal_error_mean_deg},
          {"normal_error_median_deg", comparison.normal_error_median_deg},
          {"fscore", fscore}};
}

Json RunSummaryJson(const PipelineResult& result, const PipelineOptions& options) {
  Json j;
  j["input"] = result.input;
  j["source"] = options.object.empty() ? "dataset" : "simulation";
  j["mode"] = ToString(options.mode);
  j["total_ms"] = result.total_ms;
  Json stages = Json::array(), stage_ms = Json::object();
  for (const auto& s : result.stages) {
    stages.push_back({{"stage", s.stage}, {"ms", s.ms}});
    stage_ms[s.stage] = s.ms;
  }
  j["stages"] = stages;
  j["stage_ms"] = stage_ms;
  j["views"] = result.dataset.views.size();
  if (result.centering) {
    Json c = result.centering->ToJson();
    j["centring"] = {{"status", c["status"]},
                     {"message", c["message"]},
                     {"iterations", result.centering->iterations.size()},
                     {"rough_center", c["rough_center"]},
                     {"rough_radius", c["rough_radius"]}};
  }
  if (result.refinement) j["pose_refinement"] = result.refinement->ToJson();
  j["center"] = ToJson(result.center);
  j["center_rms_ray_distance_m"] = result.center_rms_ray_distance;
  j["bounding_sphere"] = {{"center", ToJson(result.sphere.center)},
                          {"radius", result.sphere.radius},
                          {"extent_radius", result.sphere.extent_radius},
                          {"grow_steps", result.sphere.grow_steps},
                          {"message", result.sphere.message}};
  j["method"] = options.method;
  j["ns"] = result.run.sphere_points();
  j["planning"] = result.run.ToJson();
  j["grasp"] = GraspSummaryJson(result.run.planner, options.planner);
  if (result.grasp_truth) {
    const Json truth = GroundTruthToJson(*result.grasp_truth);
    j["grasp"]["ground_truth"] = {{"max_gap_mm", truth["max_gap_mm"]},
                                  {"contacts_on_air", truth["contacts_on_air"]},
                                  {"epsilon_l1", truth["epsilon_l1"]},
                                  {"force_closure", truth["force_closure"]},
                                  {"holds", truth["holds"]},
                                  {"model", truth["model"]},
                                  {"nearest_point_force_closure", truth["nearest_point"]["force_closure"]}};
  }
  if (result.accuracy) j["accuracy"] = result.accuracy->ToJson();
  j["time_to_final_grasp_ms"] = result.run.stats.time_to_final_grasp_ms;
  if (result.other_run) {
    j["other_run"] = result.other_run->ToJson();
    j["mode_comparison"] = CompareRuns(result.run, *result.other_run);
  }
  j["figures"] = result.figures;
  return j;
}

namespace {

// The report's interactive view: the final surface meshed on the grid (its fixed points as a
// hidden layer), the contacts with their normals and the finger trajectories.
Scene3D RunScene(const PipelineResult& result) {
  const auto& run = result.run;
  const SurfaceSnapshot& surface = *run.stats.final_snapshot;
  const SceneExtent extent = ExtentOf(surface);
  Scene3D scene("final surface and grasp");
  SurfaceMeshSummary mesh_summary;
  const TriangleMesh mesh = SnapshotToMesh(surface, &mesh_summary);
  LayerStyle surface_style;
  surface_style.color = colors::kLightGrey;
  scene.AddMesh("surface (" + std::to_string(mesh_summary.faces) + " faces, " + std::to_string(mesh_summary.holes) +
                    " holes)",
                mesh, surface_style);
  std::vector<Eigen::Vector3d> fixed;
  for (std::size_t i = 0; i < surface.positions.size(); ++i)
    if (surface.states[i] == PointState::kFixed) fixed.push_back(surface.positions[i]);
  LayerStyle points_style;
  points_style.color = colors::kBlue;
  points_style.visible = false;
  scene.AddPoints("fixed points", fixed, extent.radius * 0.012, points_style);
  const auto& contacts = run.planner.grasp.contacts;
  std::vector<Eigen::Vector3d> positions, normals;
  std::vector<std::string> labels;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    positions.push_back(contacts[k].position);
    normals.push_back(contacts[k].normal);
    labels.push_back("finger " + std::to_string(k + 1));
  }
  LayerStyle contact_style;
  contact_style.color = colors::kRed;
  scene.AddMarkers("contacts", positions, extent.radius * 0.04, contact_style, labels);
  scene.AddArrows("contact normals", positions, normals, extent.radius * 0.3, contact_style);
  LayerStyle path_style;
  path_style.color = colors::kGreen;
  scene.AddPolylines("finger trajectories", run.finger_paths, path_style);
  return scene;
}

}  // namespace

void WriteRunReport(const PipelineResult& result, const PipelineOptions& options, const fs::path& dir) {
  HtmlReport report("fvg-run: " + result.input);
  const auto& run = result.run;
  const auto& g = run.planner.grasp;
  report.AddParagraph("Floating Visual Grasp, end to end: " +
                      std::string(options.object.empty() ? "real dataset " : "simulated object ") + result.input +
                      ", " + std::to_string(result.dataset.views.size()) + " views, ns = " +
                      std::to_string(run.sphere_points()) + ", " + run.reconstruction.method + ", " + ToString(run.mode) + " mode.");
  report.AddSection("Result");
  report.AddTable(Json{{"planner status", ToString(run.planner.status)},
                       {"planner message", run.planner.message},
                       {"objective", ToString(options.planner.objective)},
                       {"CEI (deg)", g.geometry.cei_deg},
                       {"EEGI (deg)", g.geometry.eegi_deg},
                       {"prism area (m^2)", g.geometry.prism_area},
                       {"epsilon L1", g.wrench.epsilon_l1},
                       {"force closure", g.wrench.force_closure},
                       {"time to final grasp (ms)", run.stats.time_to_final_grasp_ms},
                       {"whole run (ms)", result.total_ms},
                       {"reconstruction iterations", run.stats.reconstruction_iterations},
                       {"points fixed / lost", std::to_string(run.reconstruction.points.size()) + " / " +
                                                   std::to_string(run.points_lost())},
                       {"planner snapshots seen / published", std::to_string(run.stats.planner_updates) + " / " +
                                                                  std::to_string(run.stats.snapshots_published)}},
                  "final grasp");
  if (result.grasp_truth) {
    const GroundTruthScore& t = *result.grasp_truth;
    report.AddSubsection("The grasp on the real object");
    const double pad_mm = t.contacts.empty() ? 0.0 : 1e3 * t.contacts.front().pad_radius;
    report.AddParagraph("The planner sees the visual hull, which contains the object but bulges over cavities and "
                        "between the views. Each fingertip pad (a sphere of the finger's link radius, " +
                        Fixed(pad_mm, 1) + " mm) closes along its approach from " + Fixed(1e3 * t.approach_distance, 1) +
                        " mm back until it touches the ground-truth mesh (" + t.source +
                        "); the contact normal points from the touching point to the pad's centre, as a fingertip "
                        "feels an edge. A pad that must travel more than " + Fixed(1e3 * t.on_air_gap, 1) +
                        " mm beyond the planned contact, or misses, closes on air. Beside it, the nearest true point "
                        "to each planned contact and its face normal.");
    auto gap = [](double m) { return std::isfinite(m) ? Fixed(1e3 * m, 2) : std::string("misses"); };
    Json contacts = Json::array();
    for (std::size_t f = 0; f < t.contacts.size(); ++f) {
      const auto& c = t.contacts[f];
      contacts.push_back({{"finger", f < result.hand.fingers.size() ? result.hand.fingers[f].name : std::to_string(f)},
                          {"gap (mm)", gap(c.signed_gap)},
                          {"normal error (deg)", Fixed(c.normal_error_deg, 1)},
                          {"on air", c.on_air},
                          {"nearest-point gap (mm)", Fixed(1e3 * c.nearest_signed_gap, 2)},
                          {"nearest-point normal error (deg)", Fixed(c.nearest_normal_error_deg, 1)}});
    }
    report.AddTable(contacts, "contacts against the ground truth (gap > 0: the finger travels beyond the planned contact)",
                    true,
                    {"finger", "gap (mm)", "normal error (deg)", "on air", "nearest-point gap (mm)",
                     "nearest-point normal error (deg)"});
    report.AddTable(Json{{"largest gap (mm)", gap(t.max_gap)},
                         {"contacts on air", t.contacts_on_air},
                         {"CEI on the object (deg)", t.geometry.cei_deg},
                         {"EEGI on the object (deg)", t.geometry.eegi_deg},
                         {"epsilon L1 on the object", t.wrench.epsilon_l1},
                         {"force closure on the object", t.wrench.force_closure},
                         {"force closure at the nearest points", t.nearest.wrench.force_closure},
                         {"torque scale (m)", t.wrench.torque_scale}},
                    "epsilon with the same torque origin and scale as on the reconstruction");
  }
  auto figure = [&](const std::string& name, const std::string& caption) {
    const std::string rel = "figures/" + name;
    if (std::find(result.figures.begin(), result.figures.end(), rel) != result.figures.end())
      report.AddImage(rel, caption);
  };
  if (run.stats.final_snapshot != nullptr)
    report.AddViewer3D({RunScene(result)}, "Final surface (meshed on the sphere grid; surface_mesh.ply), contacts "
                                           "with their normals and finger trajectories. Layers can be turned off.");
  figure("grasp.png", "Final surface (fixed points, shaded by normal), final contacts with normals and outer "
                      "triangle, sequence of grasp points (blue) and finger trajectories (green) (paper Figs. 7/8).");
  figure("grasp_top.png", "The same, from the top.");
  figure("indices.png", "Quality indices of the target grasp over the planner's sequence of targets.");

  if (result.accuracy) {
    const ReconstructionAccuracy& a = *result.accuracy;
    const SurfaceComparison& c = a.comparison;
    report.AddSection("Accuracy against the ground truth");
    report.AddParagraph(
        "The " + std::to_string(a.points) + " fixed points of the final surface against " + a.truth +
        ": each point's distance to the true surface (accuracy), and the distance of " +
        std::to_string(c.truth_to_result.count) +
        " area samples of the true surface to the nearest fixed point (completeness). The surface samples the "
        "visual hull, which contains the object: accuracy measures how far the hull bulges where no view carves.");
    auto row = [](const std::string& what, const DistanceStats& d) {
      return Json{{"distances", what},           {"mean (mm)", Fixed(1e3 * d.mean, 3)},
                  {"median (mm)", Fixed(1e3 * d.median, 3)}, {"p95 (mm)", Fixed(1e3 * d.p95, 3)},
                  {"max (mm)", Fixed(1e3 * d.max, 3)},       {"rms (mm)", Fixed(1e3 * d.rms, 3)}};
    };
    report.AddTable(Json::array({row("surface -> truth (accuracy)", c.result_to_truth),
                                 row("truth -> surface (completeness)", c.truth_to_result)}),
                    "distances (Chamfer " + Fixed(1e3 * c.chamfer, 3) + " mm, Hausdorff " + Fixed(1e3 * c.hausdorff, 3) +
                        " mm; normal error mean " + Fixed(c.normal_error_mean_deg, 1) + " deg, median " +
                        Fixed(c.normal_error_median_deg, 1) + " deg)",
                    true, {"distances", "mean (mm)", "median (mm)", "p95 (mm)", "max (mm)", "rms (mm)"});
    Json fscore = Json::array();
    for (const auto& at : a.at_distance)
      fscore.push_back({{"tau (mm)", Fixed(1e3 * at.tau_m, 1)},
                        {"precision", Fixed(at.precision, 4)},
                        {"completeness (recall)", Fixed(at.recall, 4)},
                        {"F-score", Fixed(at.fscore, 4)}});
    report.AddTable(fscore, "F-score at distance tau (precision: surface within tau of the truth; completeness: "
                            "true surface within tau of the surface)",
                    true, {"tau (mm)", "precision", "completeness (recall)", "F-score"});
  }

  report.AddSection("Wall time per stage");
  Json stages = Json::array();
  for (const auto& s : result.stages) stages.push_back({{"stage", s.stage}, {"ms", s.ms}});
  stages.push_back({{"stage", "total"}, {"ms", result.total_ms}});
  report.AddTable(stages, "", true, {"stage", "ms"});
  figure("stage_times.png", "Wall time of each stage.");
  report.AddTable(run.stats.ToJson(), "reconstruction || planning (" + ToString(run.mode) + ")");
  if (result.other_run) {
    report.AddSubsection("Threaded against lock-step on the same input");
    report.AddTable(CompareRuns(run, *result.other_run), "first value: " + ToString(run.mode) + ", second: " +
                                                             ToString(result.other_run->mode));
  }

  if (result.centering) {
    report.AddSection("Detection and centring");
    report.AddParagraph(result.centering->message);
    figure("centring.png", "Visual servoing: image error per iteration and the camera's path above the table.");
    Json its = Json::array();
    for (const auto& it : result.centering->iterations)
      its.push_back({{"iteration", it.iteration},
                     {"camera x (m)", it.camera_center.x()},
                     {"camera y (m)", it.camera_center.y()},
                     {"centroid u", it.centroid.x()},
                     {"centroid v", it.centroid.y()},
                     {"error (px)", it.error_norm_px},
                     {"depth estimate (m)", it.depth_estimate}});
    report.AddTable(its, "centring iterations", true,
                    {"iteration", "camera x (m)", "camera y (m)", "centroid u", "centroid v", "error (px)"});
  }
  report.AddSection("Acquisition and silhouettes");
  figure("stations.png", "Camera stations (paper Fig. 2): frusta, optical axes through the estimated centre, "
                         "rings of stations.");
  figure("silhouettes.png", "Silhouettes by blob analysis.");
  report.AddTable(Json{{"centre", ToJson(result.center)},
                       {"ray rms distance (m)", result.center_rms_ray_distance},
                       {"bounding sphere radius (m)", result.sphere.radius},
                       {"grow steps", result.sphere.grow_steps},
                       {"message", result.sphere.message}},
                  "centre of mass and bounding sphere");
  if (result.refinement) report.AddTable(result.refinement->ToJson(), "pose refinement");

  report.AddSection("Reconstruction");
  figure("reconstruction_steps.png", "Intermediate steps of the sphere compression seen from one view (paper "
                                     "Fig. 4): fixed points blue (shaded), moving grey, entered once orange.");
  {
    // The method's summary as summary.json holds it: its single values (lists such as the
    // centres stay in summary.json).
    Json table = Json::object();
    for (const auto& [key, value] : result.summary.at("planning").at("reconstruction").items())
      if (!value.is_array() && !value.is_object()) table[key] = value;
    report.AddTable(table, "reconstruction (" + run.reconstruction.method + ")");
  }

  report.AddSection("Files");
  report.AddRawHtml(
      "<ul><li><a href=\"surface.ply\">surface.ply</a></li><li><a href=\"surface_mesh.ply\">surface_mesh.ply</a></li><li><a href=\"grasp.json\">grasp.json</a></li>"
      "<li><a href=\"trajectories.json\">trajectories.json</a></li><li><a href=\"summary.json\">summary.json</a></li>" +
      std::string(options.object.empty() ? "" : "<li><a href=\"dataset/dataset.json\">dataset/</a></li>") +
      "<li><a href=\"silhouettes/dataset.json\">silhouettes/</a></li></ul>");
  report.Write(dir / "report.html");
}

}  // namespace fvg
