#include "fvg/pipeline/paper_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <opencv2/imgproc.hpp>

#include "fvg/core/error.h"
#include "fvg/figures/plot.h"
#include "fvg/figures/scene_figure.h"
#include "fvg/io/image_io.h"
#include "outputs.h"

namespace fvg {

namespace fs = std::filesystem;

namespace {
std::string Num(double v, const char* format = "%.3g") {
  char buffer[48];
  std::snprintf(buffer, sizeof(buffer), format, v);
  return buffer;
}
}  // namespace

SceneExtent ExtentOf(const SurfaceSnapshot& snapshot) {
  SceneExtent e;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  int n = 0;
  for (std::size_t i = 0; i < snapshot.positions.size(); ++i) {
    if (snapshot.states[i] == PointState::kLost) continue;
    lo = lo.cwiseMin(snapshot.positions[i]);
    hi = hi.cwiseMax(snapshot.positions[i]);
    ++n;
  }
  if (n == 0) {
    e.center = snapshot.center;
    e.radius = 0.1;
    return e;
  }
  e.center = 0.5 * (lo + hi);
  e.radius = std::max(1e-3, 0.5 * (hi - lo).norm());
  return e;
}

void WriteStationsFigure(const fs::path& path, const std::vector<Camera>& cameras, const Eigen::Vector3d& center,
                         const std::vector<Eigen::Vector3d>& object_points,
                         const std::vector<Eigen::Vector3d>& object_normals, const std::string& title, int width,
                         int height) {
  Require(!cameras.empty(), "stations figure: no cameras");
  double extent = 0.0;
  for (const auto& c : cameras) extent = std::max(extent, (c.Center() - center).norm());
  const Eigen::Vector3d look_at = center + Eigen::Vector3d(0, 0, 0.25 * extent);
  SceneFigure figure(OrbitCamera(look_at, extent * 1.05, -65.0, 28.0, width, height, 35.0));
  figure.SetTitle(title);
  figure.AddGroundGrid(Eigen::Vector3d(center.x(), center.y(), 0.0), extent, 10);
  figure.AddWorldAxes(Eigen::Vector3d(center.x(), center.y(), 0.0) + Eigen::Vector3d(-extent, -extent, 0) * 0.9,
                      0.25 * extent);
  if (!object_points.empty()) figure.AddShadedPoints(object_points, object_normals, colors::kBlue, 1, "object (reconstructed)");
  figure.AddMarker(center, colors::kRed, 5, "c", "estimated centre");
  // Rings: cameras grouped by height (and distance from the axis) traced as circles.
  std::map<long, std::vector<const Camera*>> rings;
  for (const auto& c : cameras) {
    const Eigen::Vector3d d = c.Center() - center;
    if (std::hypot(d.x(), d.y()) < 1e-3 * extent) continue;  // the top view
    rings[std::lround(d.z() / (0.02 * extent))].push_back(&c);
  }
  int ring_id = 0;
  for (const auto& [key, members] : rings) {
    if (members.size() < 3) continue;
    double radius = 0.0, z = 0.0;
    for (const Camera* c : members) {
      const Eigen::Vector3d d = c->Center() - center;
      radius += std::hypot(d.x(), d.y());
      z += c->Center().z();
    }
    radius /= members.size();
    z /= members.size();
    std::vector<Eigen::Vector3d> circle;
    for (int k = 0; k < 96; ++k) {
      const double a = 2 * M_PI * k / 96;
      circle.push_back(Eigen::Vector3d(center.x() + radius * std::cos(a), center.y() + radius * std::sin(a), z));
    }
    figure.AddPolyline(circle, colors::kGrey, 1, ++ring_id == 1 ? "camera path (rings)" : "", true);
  }
  for (std::size_t i = 0; i < cameras.size(); ++i) {
    const double axis = (cameras[i].Center() - center).norm();
    figure.AddCameraFrustum(cameras[i], 0.12 * extent, colors::kOrange, std::to_string(i), axis,
                            i == 0 ? "stations (frustum, optical axis)" : "");
  }
  figure.SetFootnote("n = " + std::to_string(cameras.size()) + " views; distances in metres; grid cell " +
                     Num(extent / 5.0) + " m");
  figure.Save(path);
}

cv::Mat RenderSnapshot(const SurfaceSnapshot& snapshot, const Camera& view, const std::string& title,
                       bool show_lost) {
  SceneFigure figure(view);
  figure.SetTitle(title);
  figure.SetShowLegend(false);
  std::vector<Eigen::Vector3d> fixed, fixed_normals, moving, entered, lost;
  const bool normals = snapshot.normals.size() == snapshot.positions.size();
  for (std::size_t i = 0; i < snapshot.positions.size(); ++i) {
    switch (snapshot.states[i]) {
      case PointState::kFixed:
        fixed.push_back(snapshot.positions[i]);
        if (normals) fixed_normals.push_back(snapshot.normals[i]);
        break;
      case PointState::kMoving: moving.push_back(snapshot.positions[i]); break;
      case PointState::kEntered: entered.push_back(snapshot.positions[i]); break;
      case PointState::kLost: lost.push_back(snapshot.positions[i]); break;
    }
  }
  figure.AddPoints(moving, colors::kGrey, 1);
  figure.AddPoints(entered, colors::kOrange, 1);
  figure.AddShadedPoints(fixed, fixed_normals, colors::kBlue, 1);
  if (show_lost) figure.AddPoints(lost, colors::kRed, 1);
  figure.SetFootnote("fixed " + std::to_string(fixed.size()) + ", moving " +
                     std::to_string(moving.size() + entered.size()) + ", lost " + std::to_string(lost.size()));
  return figure.Render();
}

void WriteReconstructionStepsFigure(const fs::path& path,
                                    const std::vector<std::shared_ptr<const SurfaceSnapshot>>& snapshots,
                                    const Camera& view, int panels, const std::string& title) {
  Require(!snapshots.empty(), "reconstruction figure: no snapshots were kept");
  panels = std::max(1, std::min<int>(panels, static_cast<int>(snapshots.size())));
  std::vector<cv::Mat> tiles;
  std::vector<std::string> captions;
  for (int k = 0; k < panels; ++k) {
    const std::size_t i = panels > 1 ? static_cast<std::size_t>(std::lround(
                                           static_cast<double>(k) * (snapshots.size() - 1) / (panels - 1)))
                                     : snapshots.size() - 1;
    const auto& s = *snapshots[i];
    tiles.push_back(RenderSnapshot(s, view, ""));
    captions.push_back("iteration " + std::to_string(s.iteration) + (s.final ? " (final)" : ""));
  }
  cv::Mat tiled = TileImages(tiles, captions, 3, title);
  // Legend for the colours, once for the whole figure.
  const int y = tiled.rows - 8;
  int x = 10;
  const std::pair<const char*, cv::Scalar> keys[] = {
      {"fixed", colors::kBlue}, {"moving", colors::kGrey}, {"entered once", colors::kOrange}};
  cv::Mat legend(24, tiled.cols, CV_8UC3, cv::Scalar::all(255));
  for (const auto& [label, color] : keys) {
    cv::circle(legend, {x + 5, 12}, 5, color, cv::FILLED, cv::LINE_AA);
    cv::putText(legend, label, {x + 15, 17}, cv::FONT_HERSHEY_SIMPLEX, 0.45, colors::kBlack, 1, cv::LINE_AA);
    x += 130;
  }
  (void)y;
  cv::vconcat(tiled, legend, tiled);
  WriteImageAtomic(path, tiled);
}

void WriteGraspFigure(const fs::path& path, const SurfaceSnapshot& surface, const PlannerResult& planner,
                      const std::vector<std::vector<Eigen::Vector3d>>& finger_paths, const Camera& view,
                      const std::string& title) {
  SceneFigure figure(view);
  figure.SetTitle(title);
  const SceneExtent extent = ExtentOf(surface);
  std::vector<Eigen::Vector3d> points, normals;
  FixedSurfacePoints(surface, &points, &normals);
  figure.AddShadedPoints(points, normals, cv::Scalar(190, 175, 160), 2, "reconstructed surface");
  // Sequence of grasp points (every target), small blue markers.
  std::vector<Eigen::Vector3d> sequence;
  for (const auto& t : planner.targets)
    for (const auto& p : t.positions) sequence.push_back(p);
  figure.AddPoints(sequence, colors::kBlue, 2, "sequence of grasp points");
  for (std::size_t f = 0; f < finger_paths.size(); ++f)
    figure.AddPolyline(finger_paths[f], colors::kGreen, 2, f == 0 ? "finger trajectories" : "");
  const auto& grasp = planner.grasp;
  if (grasp.geometry.prism_vertices.size() >= 3)
    figure.AddPolyline(grasp.geometry.prism_vertices, colors::kPurple, 1, "outer triangle (prism section)", true);
  for (std::size_t f = 0; f < grasp.contacts.size(); ++f) {
    const auto& c = grasp.contacts[f];
    figure.AddArrow(c.position, c.normal, 0.35 * extent.radius, colors::kRed, 2, f == 0 ? "contact normals" : "");
    std::string label = "f";  // (not "f" + to_string: GCC 12's -Wrestrict misfires on that)
    label += std::to_string(f);
    figure.AddMarker(c.position, colors::kRed, 6, label, f == 0 ? "final contacts" : "");
  }
  figure.SetFootnote("CEI " + Num(grasp.geometry.cei_deg, "%.2f") + " deg, EEGI " +
                     Num(grasp.geometry.eegi_deg, "%.2f") + " deg, prism area " +
                     Num(grasp.geometry.prism_area * 1e4, "%.2f") + " cm^2, eps_L1 " +
                     Num(grasp.wrench.epsilon_l1, "%.3f") + (grasp.wrench.force_closure ? ", force closure" : "") +
                     "; status " + ToString(planner.status));
  figure.Save(path);
}

void WriteIndicesFigure(const fs::path& path, const PlannerResult& planner, double max_cei_deg,
                        double max_eegi_deg) {
  std::vector<double> x, cei, eegi, area;
  for (std::size_t i = 0; i < planner.targets.size(); ++i) {
    const auto& t = planner.targets[i];
    x.push_back(static_cast<double>(i));
    cei.push_back(t.cei_deg);
    eegi.push_back(t.eegi_deg);
    area.push_back(t.prism_area * 1e4);
  }
  if (x.empty()) {
    x.push_back(0);
    cei.push_back(planner.grasp.geometry.cei_deg);
    eegi.push_back(planner.grasp.geometry.eegi_deg);
    area.push_back(planner.grasp.geometry.prism_area * 1e4);
  }
  Plot angles("grasp indices over the sequence of targets", "target (grasp configuration) index", "degrees");
  angles.AddLine("CEI", cei, x);
  angles.AddLine("EEGI", eegi, x);
  angles.AddHorizontalLine(max_cei_deg, "Phi_CEI = " + Num(max_cei_deg, "%.0f"), colors::Palette(0));
  angles.AddHorizontalLine(max_eegi_deg, "Phi_EEGI = " + Num(max_eegi_deg, "%.0f"), colors::Palette(1));
  angles.options().y_min = 0.0;
  Plot prism("circumscribing prism (outer triangle) area", "target (grasp configuration) index", "area (cm^2)");
  prism.AddLine("prism area", area, x).color = colors::kGreen;
  // Snapshot iteration of each target, to read the sequence against the reconstruction.
  std::vector<double> iterations;
  for (const auto& t : planner.targets) iterations.push_back(t.snapshot_iteration);
  cv::Mat top = angles.Render(900, 380), bottom = prism.Render(900, 300);
  if (!iterations.empty()) {
    Plot iter("reconstruction iteration of each target", "target (grasp configuration) index", "iteration");
    iter.AddLine("snapshot iteration", iterations, x).color = colors::kGrey;
    iter.options().legend = false;
    cv::Mat third = iter.Render(900, 220);
    cv::vconcat(std::vector<cv::Mat>{top, bottom, third}, top);
  } else {
    cv::vconcat(top, bottom, top);
  }
  WriteImageAtomic(path, top);
}

void WriteCentringFigure(const fs::path& path, const CenteringResult& centering) {
  std::vector<double> it, err;
  for (const auto& r : centering.iterations) {
    it.push_back(r.iteration);
    err.push_back(r.error_norm_px);
  }
  Plot error_plot("centring: blob centroid to principal point", "iteration", "error (px)");
  error_plot.AddLine("|centroid - principal point|", err, it);
  error_plot.options().y_min = 0.0;
  cv::Mat left = error_plot.Render(560, 420);

  Plot path_plot("camera path above the table (top view)", "x (m)", "y (m)");
  std::vector<double> xs, ys;
  for (const auto& r : centering.iterations) {
    xs.push_back(r.camera_center.x());
    ys.push_back(r.camera_center.y());
  }
  auto& s = path_plot.AddLine("camera centre", ys, xs);
  s.markers = true;
  path_plot.AddScatter("rough centre (x, y)", {centering.rough_center.x()}, {centering.rough_center.y()}).color =
      colors::kRed;
  if (!centering.iterations.empty())
    path_plot.AddScatter("start", {xs.front()}, {ys.front()}).color = colors::kBlack;
  cv::Mat right = path_plot.Render(560, 420);
  cv::Mat both;
  cv::hconcat(left, right, both);
  WriteImageAtomic(path, both);
}

void WriteStageTimesFigure(const fs::path& path, const std::vector<std::string>& stages,
                           const std::vector<double>& ms, const std::string& title) {
  if (stages.empty()) return;
  BarPlot bars(title, "", "ms");
  std::vector<std::string> short_names;
  for (const auto& s : stages) short_names.push_back(s.size() > 14 ? s.substr(0, 13) + "." : s);
  bars.SetCategories(short_names);
  bars.AddSeries("wall time", ms);
  bars.Save(path, std::max(720, 110 * static_cast<int>(stages.size())), 420);
}

}  // namespace fvg
