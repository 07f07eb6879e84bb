// metrics.csv / metrics.json / report.html of fvg-eval: tables, plots (fvg::Plot: PNG + SVG +
// CSV), an interactive 3D view per dataset (fvg::Scene3D) and each result kept as PLY.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/eval/evaluation.h"
#include "fvg/figures/html_report.h"
#include "fvg/figures/plot.h"
#include "fvg/figures/scene3d.h"
#include "fvg/figures/scene_figure.h"
#include "fvg/io/image_io.h"
#include "fvg/io/mesh_io.h"

namespace fvg {
namespace {

const std::vector<std::string> kColumns{
    "dataset", "method", "status", "views", "time_ms", "peak_rss_mb", "points", "faces", "closed", "volume",
    "acc_mean", "acc_median", "acc_p95", "acc_max", "comp_mean", "comp_median", "comp_p95", "hausdorff", "chamfer",
    "normal_err_mean_deg", "normal_err_median_deg", "volume_iou", "sil_iou_kfold", "sil_iou_min",
    "dist_to_hull_mean", "dist_to_hull_p95", "dist_to_hull_max", "sil_iou_views_mean", "sil_iou_views_min",
    "grasp_status", "grasp_source", "grasp_cei_deg", "grasp_eegi_deg", "grasp_epsilon", "grasp_force_closure", "grasp_gt_epsilon",
    "grasp_gt_force_closure", "grasp_gt_max_gap_mm", "grasp_gt_on_air", "message"};

std::string Cell(const Json& v) {
  if (v.is_null()) return "";
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!std::isfinite(d)) return "";
    std::ostringstream os;
    os.precision(6);
    os << d;
    return os.str();
  }
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// The registered method's colour; grey for another tool's result.
cv::Scalar MethodColour(const std::string& m) {
  if (!HasReconstructor(m)) return {120, 120, 120};
  const std::array<int, 3> bgr = MakeReconstructor(m)->Colour();
  return {static_cast<double>(bgr[0]), static_cast<double>(bgr[1]), static_cast<double>(bgr[2])};
}

std::string Fmt(double v, int prec = 3) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

// The 99th percentile of every method's distances (mm): the plots' range, so one outlier does not
// squeeze the rest.
double DistanceRangeMm(const std::vector<const MethodEvaluation*>& evs) {
  double range = 0.0;
  for (const auto* e : evs) {
    if (e->distances.empty()) continue;
    std::vector<double> d = e->distances;
    const std::size_t k = static_cast<std::size_t>(0.99 * (d.size() - 1));
    std::nth_element(d.begin(), d.begin() + k, d.end());
    range = std::max(range, 1000.0 * d[k]);
  }
  return range > 0 ? range : 1.0;
}

std::vector<double> Millimetres(const std::vector<double>& metres) {
  std::vector<double> mm(metres.size());
  std::transform(metres.begin(), metres.end(), mm.begin(), [](double d) { return 1000.0 * d; });
  return mm;
}

// The distribution of result->truth distances (mm), one series per method: cumulative
// (fraction within) or a histogram (fraction of samples per bin), over [0, 99th percentile].
Plot DistancePlot(const std::string& title, const std::vector<const MethodEvaluation*>& evs, bool cumulative) {
  PlotOptions o;
  o.title = title;
  o.x_label = "distance result -> truth (mm)";
  o.y_label = cumulative ? "fraction of the result's surface within" : "fraction of samples";
  o.x_min = 0.0;
  o.x_max = DistanceRangeMm(evs);
  o.y_min = 0.0;
  if (cumulative) o.y_max = 1.0;
  Plot plot(o);
  const std::vector<double> edges = UniformBinEdges(0.0, *o.x_max, 30);
  for (const auto* e : evs) {
    if (e->distances.empty()) continue;
    const std::vector<double> mm = Millimetres(e->distances);
    PlotSeries& series = cumulative ? plot.AddCdf(e->method, mm) : plot.AddHistogram(e->method, mm, edges);
    series.color = MethodColour(e->method);
  }
  return plot;
}

// A measure against time (log axis), one series per method, each point labelled by its dataset.
Plot ScatterPlot(const std::string& title, const std::string& ylabel, const std::vector<MethodEvaluation>& all,
                 const std::string& key, double yscale) {
  PlotOptions o;
  o.title = title;
  o.x_label = "time (ms)";
  o.y_label = ylabel;
  o.x_log = true;
  Plot plot(o);
  std::map<std::string, std::tuple<std::vector<double>, std::vector<double>, std::vector<std::string>>> by_method;
  std::vector<std::string> order;
  for (const auto& e : all) {
    const Json& t = e.metrics["time_ms"];
    const Json& y = e.metrics[key];
    if (!t.is_number() || !y.is_number() || !std::isfinite(y.get<double>()) || !(t.get<double>() > 0)) continue;
    if (!by_method.count(e.method)) order.push_back(e.method);
    auto& [xs, ys, labels] = by_method[e.method];
    xs.push_back(t.get<double>());
    ys.push_back(y.get<double>() * yscale);
    labels.push_back(e.dataset);
  }
  for (const auto& m : order) {
    const auto& [xs, ys, labels] = by_method[m];
    plot.AddScatter(m, xs, ys, labels).color = MethodColour(m);
  }
  return plot;
}

// A shaded picture of a result seen by a camera (painter's algorithm for meshes, dots for points).
cv::Mat ResultPicture(const Reconstruction& r, const Camera& cam) {
  const double scale = std::min(1.0, 400.0 / cam.intrinsics.width);
  const int W = std::max(1, static_cast<int>(cam.intrinsics.width * scale));
  const int H = std::max(1, static_cast<int>(cam.intrinsics.height * scale));
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(40, 40, 40));
  const Eigen::Vector3d light = cam.OpticalAxis() * -1.0;
  if (r.is_mesh) {
    std::vector<std::pair<double, std::size_t>> order;
    for (std::size_t f = 0; f < r.mesh.faces.size(); ++f) {
      const auto& t = r.mesh.faces[f];
      const Eigen::Vector3d c = (r.mesh.vertices[t[0]] + r.mesh.vertices[t[1]] + r.mesh.vertices[t[2]]) / 3.0;
      order.emplace_back(-cam.Depth(c), f);
    }
    std::sort(order.begin(), order.end());
    std::vector<cv::Point> tri(3);
    for (const auto& [negdepth, f] : order) {
      const auto& t = r.mesh.faces[f];
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        const auto px = cam.ProjectWorld(r.mesh.vertices[t[k]]);
        if (!px || px->cwiseAbs().maxCoeff() > 1e5) ok = false;
        else tri[k] = cv::Point(static_cast<int>(px->x() * scale * 16), static_cast<int>(px->y() * scale * 16));
      }
      if (!ok) continue;
      const Eigen::Vector3d& a = r.mesh.vertices[t[0]];
      const Eigen::Vector3d n = (r.mesh.vertices[t[1]] - a).cross(r.mesh.vertices[t[2]] - a).normalized();
      const double shade = 0.25 + 0.75 * std::max(0.0, n.dot(light));
      cv::fillConvexPoly(img, tri, cv::Scalar(200 * shade, 220 * shade, 230 * shade), cv::LINE_AA, 4);
    }
  } else {
    for (std::size_t i = 0; i < r.points.size(); ++i) {
      const auto px = cam.ProjectWorld(r.points[i]);
      if (!px) continue;
      cv::Scalar colour(200, 220, 230);
      if (i < r.normals.size()) {
        const Eigen::Vector3d& n = r.normals[i];
        colour = cv::Scalar(127 + 127 * n.z(), 127 + 127 * n.y(), 127 + 127 * n.x());
      }
      cv::circle(img, cv::Point(static_cast<int>(px->x() * scale), static_cast<int>(px->y() * scale)), 1, colour, cv::FILLED);
    }
  }
  return img;
}

std::string Safe(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  return s;
}

// One layer name per result: "<method> (<n> faces)" or "<method> (<n> points)".
std::string LayerName(const MethodEvaluation& e) {
  const Reconstruction& r = e.result;
  return e.method + (r.is_mesh ? " (" + std::to_string(r.mesh.faces.size()) + " faces)"
                               : " (" + std::to_string(r.points.size()) + " points)");
}

// The dataset's results in one 3D scene: the truth (when known), each result as a mesh (the
// sphere methods' grid mesh) coloured by its per-vertex error when there is a truth, and the
// sphere methods' points as hidden layers. Only the first result is shown when the view opens.
Scene3D DatasetScene(const EvalInputs& in, const std::vector<const MethodEvaluation*>& evs) {
  Scene3D scene(in.name);
  if (in.has_truth) {
    LayerStyle truth;
    truth.color = colors::kLightGrey;
    truth.opacity = 0.45;
    scene.AddMesh("ground truth (" + std::to_string(in.truth.faces.size()) + " faces)", in.truth, truth);
  }
  double max_error = 0.0;
  for (const auto* e : evs)
    for (const double d : e->vertex_errors) max_error = std::max(max_error, d);
  if (max_error > 0) {
    std::vector<const MethodEvaluation*> with_errors;
    for (const auto* e : evs)
      if (!e->vertex_errors.empty()) with_errors.push_back(e);
    max_error = DistanceRangeMm(with_errors) / 1000.0;
  }
  bool first = true;
  for (const auto* e : evs) {
    const Reconstruction& r = e->result;
    if (r.empty()) continue;
    LayerStyle style;
    style.color = MethodColour(e->method);
    style.visible = first;
    style.flat = HasReconstructor(e->method) && MakeReconstructor(e->method)->GetTraits().exact_visual_hull;
    std::vector<cv::Scalar> colours;
    const bool coloured = max_error > 0 && !e->vertex_errors.empty();
    if (coloured)
      for (const double d : e->vertex_errors) colours.push_back(colors::Ramp(std::min(1.0, d / max_error)));
    if (!r.mesh.faces.empty()) {
      // Sphere methods: the grid mesh's vertices are the points, in the same order.
      const bool same_vertices = r.is_mesh || r.mesh.vertices.size() == r.points.size();
      scene.AddMesh(LayerName(*e), r.mesh, style, coloured && same_vertices ? colours : std::vector<cv::Scalar>{});
    }
    if (!r.is_mesh) {
      LayerStyle points = style;
      points.visible = r.mesh.faces.empty() && first;
      scene.AddPoints(e->method + " points", r.points, in.radius * 0.01, points, coloured ? colours : std::vector<cv::Scalar>{});
    }
    first = false;
  }
  if (max_error > 0) scene.SetColorBar("distance to the ground truth", 0.0, 1000.0 * max_error, "mm");
  return scene;
}

// Each reconstruction (results/<dataset>_<method>.ply: the mesh, or the points with normals) and,
// with a truth, its vertices with the scalar property `error` (distance to the truth, metres)
// as results/<dataset>_<method>_error.ply, which CloudCompare and MeshLab show as a scalar field.
std::vector<std::string> WriteResultFiles(const std::filesystem::path& out, const MethodEvaluation& e) {
  const Reconstruction& r = e.result;
  std::vector<std::string> written;
  if (r.empty()) return written;
  const std::string stem = "results/" + Safe(e.dataset) + "_" + Safe(e.method);
  if (r.is_mesh) {
    WriteMesh(out / (stem + ".ply"), r.mesh);
  } else {
    PointCloud cloud;
    cloud.points = r.points;
    cloud.normals = r.normals;
    WritePointCloudPly(out / (stem + ".ply"), cloud);
    if (!r.mesh.faces.empty()) {
      WriteMesh(out / (stem + "_mesh.ply"), r.mesh);
      written.push_back(stem + "_mesh.ply");
    }
  }
  written.insert(written.begin(), stem + ".ply");
  if (!e.vertex_errors.empty()) {
    PointCloud errors;
    errors.points = r.is_mesh ? r.mesh.vertices : r.points;
    errors.double_properties["error"] = e.vertex_errors;
    WritePointCloudPly(out / (stem + "_error.ply"), errors);
    written.push_back(stem + "_error.ply");
  }
  return written;
}

std::vector<std::string> Relative(const SavedFigure& saved, const std::filesystem::path& out) {
  std::vector<std::string> links;
  for (const auto& p : {saved.svg, saved.csv})
    if (!p.empty()) links.push_back(std::filesystem::relative(p, out).generic_string());
  return links;
}

}  // namespace

void WriteEvaluationReport(const std::filesystem::path& out, const std::vector<EvalInputs*>& inputs,
                           const std::vector<MethodEvaluation>& results, const std::string& command) {
  EnsureDirectory(out);
  // metrics.csv and metrics.json
  // The fixed columns, then the F-score columns (one per tau) before the message.
  std::vector<std::string> fscore_columns;
  for (const auto& e : results)
    for (auto it = e.metrics.begin(); it != e.metrics.end(); ++it)
      if (it.key().rfind("fscore_", 0) == 0 &&
          std::find(fscore_columns.begin(), fscore_columns.end(), it.key()) == fscore_columns.end())
        fscore_columns.push_back(it.key());
  std::vector<std::string> columns(kColumns.begin(), kColumns.end() - 1);
  columns.insert(columns.end(), fscore_columns.begin(), fscore_columns.end());
  columns.push_back(kColumns.back());
  std::ostringstream csv;
  for (std::size_t c = 0; c < columns.size(); ++c) csv << (c ? "," : "") << columns[c];
  csv << "\n";
  Json rows = Json::array();
  for (const auto& e : results) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      std::string cell = e.metrics.contains(columns[c]) ? Cell(e.metrics[columns[c]]) : "";
      if (cell.find_first_of(",\"\n") != std::string::npos) {
        std::string quoted = "\"";
        for (char ch : cell) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch == '\n' ? ' ' : ch);
        cell = quoted + "\"";
      }
      csv << (c ? "," : "") << cell;
    }
    csv << "\n";
    Json row = e.metrics;
    for (auto it = row.begin(); it != row.end(); ++it)
      if (it->is_number_float() && !std::isfinite(it->get<double>())) *it = nullptr;
    rows.push_back(row);
  }
  WriteFileAtomic(out / "metrics.csv", csv.str());
  Json doc = {{"command", command},
              {"units", {{"distances", "m"}, {"time", "ms"}, {"memory", "MB (peak RSS of the process so far)"}}},
              {"rows", rows}};
  WriteJsonFile(out / "metrics.json", doc);

  EnsureDirectory(out / "figures");
  EnsureDirectory(out / "results");
  HtmlReport report("fvg-eval: reconstruction methods compared");
  report.AddParagraph("Command: " + command);
  report.AddParagraph(
      "Reading the distances. A visual hull contains the object: the exact hull, voxel carving and the sphere "
      "methods (which sample the hull's surface) all lie outside the true surface, up to the silhouette tolerance. "
      "Their distance from the result to the ground truth (acc_*) is therefore one-sided in a known way: it measures "
      "where no view carves (concavities such as a mug's inside, regions between views), not noise, and cannot be "
      "made small by any silhouette method. The distance from the truth to the result (comp_*) stays near zero "
      "unless silhouettes or poses are wrong. Silhouette IoU is measured in views held out of the reconstruction "
      "(k-fold over the views) and works without ground truth; dist_to_hull_* is the distance of the sphere "
      "methods' points to the exact hull of the same silhouettes (both sample the same surface, so it must be small).");
  report.AddSection("Metrics");
  std::vector<std::string> shown{"dataset", "method", "status", "views", "time_ms", "peak_rss_mb", "points", "faces",
                                 "volume", "acc_mean", "acc_p95", "comp_mean", "comp_p95", "hausdorff", "chamfer"};
  shown.insert(shown.end(), fscore_columns.begin(), fscore_columns.end());
  for (const char* c : {"normal_err_mean_deg", "volume_iou", "sil_iou_kfold", "sil_iou_views_mean", "dist_to_hull_mean",
                        "dist_to_hull_max", "message"})
    shown.push_back(c);
  auto is_distance = [](const std::string& k) {
    return k.rfind("acc_", 0) == 0 || k.rfind("comp_", 0) == 0 || k == "hausdorff" || k == "chamfer" ||
           k.rfind("dist_to_hull", 0) == 0;
  };
  // One row per result that has `required` (every result when empty): each column formatted in
  // the report's units, empty where the value is missing or not finite.
  auto rows_of = [&](const std::vector<std::string>& columns, const std::string& required) {
    Json table = Json::array();
    for (const auto& e : results) {
      if (!required.empty() && !e.metrics.contains(required)) continue;
      Json row = Json::object();
      for (const auto& c : columns) {
        const Json& v = e.metrics.contains(c) ? e.metrics[c] : Json();
        std::string cell;
        if (v.is_number_float() && std::isfinite(v.get<double>()))
          cell = Fmt(is_distance(c) ? 1000.0 * v.get<double>() : (c == "volume" ? 1e6 * v.get<double>() : v.get<double>()), 4);
        else if (!v.is_number_float())
          cell = Cell(v);
        row[c] = cell;
      }
      table.push_back(row);
    }
    return table;
  };
  const Json table = rows_of(shown, "");
  report.AddTable(table, "distances in mm, time in ms, volume in cm^3; every column in metrics.csv / metrics.json",
                  true, shown);

  // Grasps planned on the sphere methods' surfaces, scored on the object.
  const std::vector<std::string> grasp_shown{"dataset", "method", "grasp_status", "grasp_source", "grasp_cei_deg",
                                             "grasp_eegi_deg",
                                             "grasp_epsilon", "grasp_force_closure", "grasp_gt_epsilon",
                                             "grasp_gt_force_closure", "grasp_gt_max_gap_mm", "grasp_gt_on_air"};
  const Json grasp_table = rows_of(grasp_shown, "grasp_status");
  if (!grasp_table.empty()) {
    report.AddSection("Grasps on the reconstruction and on the object");
    report.AddParagraph(
        "The default planner (as fvg-plan: the compression replayed toward the surface, objective " +
        Cell(results.front().metrics.value("grasp_objective", Json())) +
        ") on each sphere method's surface; with a ground-truth mesh each fingertip pad (a sphere of the hand's link "
        "radius) closes along its approach until it touches the object, the contact normal pointing from there to the "
        "pad's centre: grasp_gt_max_gap_mm is the largest travel beyond a planned contact, grasp_gt_on_air the pads "
        "that travel more than 3 mm or miss; epsilon and force closure are recomputed there with the same torque "
        "origin and scale.");
    report.AddTable(grasp_table, "", true, grasp_shown);
  }

  report.AddSection("Accuracy against time");
  auto save = [&](const Figure& figure, const std::string& name, const std::string& caption) {
    const SavedFigure saved = figure.SaveAll(out / "figures" / (name + ".png"));
    report.AddFigure("figures/" + name + ".png", caption, Relative(saved, out));
  };
  save(ScatterPlot("symmetric Chamfer distance against time", "Chamfer (mm)", results, "chamfer", 1000.0),
       "chamfer_vs_time", "Chamfer distance to the ground truth against wall time, one point per dataset.");
  save(ScatterPlot("held-out silhouette IoU against time", "IoU", results, "sil_iou_kfold", 1.0), "siliou_vs_time",
       "Silhouette IoU in views held out of the reconstruction against wall time.");

  report.AddSection("Datasets");
  std::vector<Scene3D> scenes;
  for (const EvalInputs* in : inputs) {
    std::vector<const MethodEvaluation*> evs;
    for (const auto& e : results)
      if (e.dataset == in->name) evs.push_back(&e);
    report.AddSubsection(in->name);
    if (in->has_truth) {
      save(DistancePlot(in->name + ": distance result -> truth", evs, true), "cdf_" + Safe(in->name),
           "Cumulative distribution of the distance from area-uniform samples of each result to the ground truth.");
      save(DistancePlot(in->name + ": distance result -> truth", evs, false), "hist_" + Safe(in->name),
           "Histogram of the same distances.");
    } else {
      report.AddParagraph("No ground-truth mesh: only silhouette IoU and the distance to the exact hull.");
    }
    std::vector<std::string> files;
    for (const auto* e : evs) {
      for (const std::string& f : WriteResultFiles(out, *e)) files.push_back(f);
      if (e->result.empty() || in->cameras.empty()) continue;
      const std::string name = "result_" + Safe(in->name) + "_" + Safe(e->method);
      save(ImageFigure(ResultPicture(e->result, in->cameras[0])), name, e->method + " seen from view 0.");
    }
    if (!files.empty()) {
      std::string list = "<ul>";
      for (const auto& f : files) list += "<li><a href=\"" + HtmlEscape(f) + "\">" + HtmlEscape(f) + "</a></li>";
      report.AddRawHtml(list + "</ul>");
    }
    scenes.push_back(DatasetScene(*in, evs));
  }
  if (!scenes.empty()) {
    report.AddSection("3D view");
    report.AddViewer3D(scenes, "Every dataset's results (choose the dataset above the view; turn layers on and off on "
                               "the right), coloured by the distance of each vertex to the ground truth when it is "
                               "known, with the ground truth translucent.");
  }
  report.Write(out / "report.html");
}


}  // namespace fvg
