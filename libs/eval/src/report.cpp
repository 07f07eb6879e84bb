// metrics.csv / metrics.json / report.html with figures drawn by OpenCV.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/eval/evaluation.h"
#include "fvg/io/image_io.h"

namespace fvg {
namespace {

const std::vector<std::string> kColumns{
    "dataset", "method", "status", "views", "time_ms", "peak_rss_mb", "points", "faces", "closed", "volume",
    "acc_mean", "acc_median", "acc_p95", "acc_max", "comp_mean", "comp_median", "comp_p95", "hausdorff", "chamfer",
    "normal_err_mean_deg", "normal_err_median_deg", "volume_iou", "sil_iou_kfold", "sil_iou_min",
    "dist_to_hull_mean", "dist_to_hull_p95", "dist_to_hull_max", "grasp_status", "grasp_cei_deg", "grasp_eegi_deg",
    "grasp_epsilon", "grasp_force_closure", "grasp_gt_epsilon", "grasp_gt_force_closure", "grasp_gt_max_gap_mm",
    "grasp_gt_on_air", "message"};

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

cv::Scalar MethodColour(const std::string& m) {
  if (m == "sphere") return {40, 40, 220};
  if (m == "sphere-paper") return {40, 160, 240};
  if (m == "exact-hull") return {60, 160, 40};
  if (m == "voxel") return {200, 80, 40};
  return {120, 120, 120};
}

void Text(cv::Mat& img, const std::string& s, cv::Point p, double scale = 0.45, cv::Scalar c = {0, 0, 0}) {
  cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
}

std::string Fmt(double v, int prec = 3) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

// Cumulative distribution of result->truth distances (mm) per method.
cv::Mat DistancePlot(const std::string& title, const std::vector<const MethodEvaluation*>& evs) {
  cv::Mat img(360, 560, CV_8UC3, cv::Scalar(255, 255, 255));
  const int x0 = 60, y0 = 310, w = 460, h = 260;
  double xmax = 0.0;
  for (const auto* e : evs) {
    if (e->distances.empty()) continue;
    std::vector<double> d = e->distances;
    std::sort(d.begin(), d.end());
    xmax = std::max(xmax, 1000.0 * d[static_cast<std::size_t>(0.99 * (d.size() - 1))]);
  }
  if (xmax <= 0) xmax = 1.0;
  cv::rectangle(img, {x0, y0 - h}, {x0 + w, y0}, {0, 0, 0});
  Text(img, title, {x0, 25}, 0.5);
  Text(img, "distance result -> truth (mm), cumulative fraction", {x0, 350});
  for (int t = 0; t <= 4; ++t) {
    Text(img, Fmt(xmax * t / 4, 2), {x0 + w * t / 4 - 10, y0 + 18}, 0.4);
    Text(img, Fmt(t / 4.0, 2), {15, y0 - h * t / 4 + 5}, 0.4);
  }
  int legend = 0;
  for (const auto* e : evs) {
    if (e->distances.empty()) continue;
    std::vector<double> d = e->distances;
    std::sort(d.begin(), d.end());
    std::vector<cv::Point> pts;
    for (int s = 0; s <= 200; ++s) {
      const double x = xmax * s / 200.0 / 1000.0;
      const double frac = (std::upper_bound(d.begin(), d.end(), x) - d.begin()) / static_cast<double>(d.size());
      pts.emplace_back(x0 + static_cast<int>(w * s / 200.0), y0 - static_cast<int>(h * frac));
    }
    cv::polylines(img, pts, false, MethodColour(e->method), 2, cv::LINE_AA);
    Text(img, e->method, {x0 + w - 120, y0 - h + 20 + 18 * legend++}, 0.45, MethodColour(e->method));
  }
  return img;
}

// Scatter of a measure against time (log scale).
cv::Mat ScatterPlot(const std::string& title, const std::string& ylabel, const std::vector<MethodEvaluation>& all,
                    const std::string& key, double yscale) {
  cv::Mat img(360, 560, CV_8UC3, cv::Scalar(255, 255, 255));
  const int x0 = 70, y0 = 310, w = 450, h = 260;
  std::vector<std::tuple<double, double, const MethodEvaluation*>> pts;
  for (const auto& e : all) {
    const Json& t = e.metrics["time_ms"];
    const Json& y = e.metrics[key];
    if (!t.is_number() || !y.is_number() || !std::isfinite(y.get<double>())) continue;
    pts.emplace_back(std::log10(std::max(1e-3, t.get<double>())), y.get<double>() * yscale, &e);
  }
  cv::rectangle(img, {x0, y0 - h}, {x0 + w, y0}, {0, 0, 0});
  Text(img, title, {x0, 25}, 0.5);
  Text(img, "time (ms, log scale)", {x0 + 150, 350});
  Text(img, ylabel, {5, 45}, 0.4);
  if (pts.empty()) return img;
  double tx0 = 1e9, tx1 = -1e9, ymax = 0.0;
  for (auto& [x, y, e] : pts) {
    tx0 = std::min(tx0, x);
    tx1 = std::max(tx1, x);
    ymax = std::max(ymax, y);
  }
  tx0 = std::floor(tx0);
  tx1 = std::max(tx0 + 1, std::ceil(tx1));
  if (ymax <= 0) ymax = 1;
  for (double t = tx0; t <= tx1 + 1e-9; t += 1.0)
    Text(img, Fmt(std::pow(10.0, t), 3), {x0 + static_cast<int>(w * (t - tx0) / (tx1 - tx0)) - 10, y0 + 18}, 0.4);
  for (int t = 0; t <= 4; ++t) Text(img, Fmt(ymax * t / 4, 3), {10, y0 - h * t / 4 + 5}, 0.4);
  std::map<std::string, int> legend;
  for (auto& [x, y, e] : pts) {
    const cv::Point p(x0 + static_cast<int>(w * (x - tx0) / (tx1 - tx0)), y0 - static_cast<int>(h * y / ymax));
    cv::circle(img, p, 5, MethodColour(e->method), cv::FILLED, cv::LINE_AA);
    if (!legend.count(e->method)) {
      const int row = static_cast<int>(legend.size());
      legend[e->method] = row;
      Text(img, e->method, {x0 + w - 120, y0 - h + 20 + 18 * row}, 0.45, MethodColour(e->method));
    }
  }
  return img;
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

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

}  // namespace

void WriteEvaluationReport(const std::filesystem::path& out, const std::vector<EvalInputs*>& inputs,
                           const std::vector<MethodEvaluation>& results, const std::string& command) {
  EnsureDirectory(out);
  // metrics.csv and metrics.json
  std::ostringstream csv;
  for (std::size_t c = 0; c < kColumns.size(); ++c) csv << (c ? "," : "") << kColumns[c];
  csv << "\n";
  Json rows = Json::array();
  for (const auto& e : results) {
    for (std::size_t c = 0; c < kColumns.size(); ++c) {
      std::string cell = e.metrics.contains(kColumns[c]) ? Cell(e.metrics[kColumns[c]]) : "";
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

  // Figures
  EnsureDirectory(out / "figures");
  std::ostringstream html;
  html << "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>fvg-eval report</title>"
          "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;font-size:12px}"
          "td,th{border:1px solid #aaa;padding:2px 5px;text-align:right}img{margin:4px}</style></head><body>";
  html << "<h1>Reconstruction methods compared</h1><p>Command: <code>" << Html(command) << "</code></p>";
  html << "<p><b>Reading the distances.</b> A visual hull contains the object: the exact hull, voxel carving and the "
          "sphere methods (which sample the hull's surface) all lie outside the true surface, up to the silhouette "
          "tolerance. Their distance from the result to the ground truth (<i>acc_*</i>) is therefore one-sided in a "
          "known way: it measures where no view carves (concavities such as a mug's inside, regions between views), "
          "not noise, and cannot be made small by any silhouette method. The distance from the truth to the result "
          "(<i>comp_*</i>) stays near zero unless silhouettes or poses are wrong. Silhouette IoU is measured in views "
          "held out of the reconstruction (k-fold over the views) and works without ground truth; "
          "<i>dist_to_hull_*</i> is the distance of the sphere methods' points to the exact hull of the same "
          "silhouettes (both sample the same surface, so it must be small).</p>";
  html << "<h2>Metrics (distances in mm, time in ms)</h2><table><tr>";
  const std::vector<std::string> shown{"dataset", "method", "status", "views", "time_ms", "peak_rss_mb", "points", "faces",
                                       "volume", "acc_mean", "acc_p95", "comp_mean", "comp_p95", "hausdorff", "chamfer",
                                       "normal_err_mean_deg", "volume_iou", "sil_iou_kfold", "dist_to_hull_mean",
                                       "dist_to_hull_max", "message"};
  for (const auto& c : shown) html << "<th>" << c << "</th>";
  html << "</tr>";
  auto is_distance = [](const std::string& k) {
    return k.rfind("acc_", 0) == 0 || k.rfind("comp_", 0) == 0 || k == "hausdorff" || k == "chamfer" ||
           k.rfind("dist_to_hull", 0) == 0;
  };
  for (const auto& e : results) {
    html << "<tr>";
    for (const auto& c : shown) {
      const Json& v = e.metrics.contains(c) ? e.metrics[c] : Json();
      std::string cell;
      if (v.is_number_float() && std::isfinite(v.get<double>()))
        cell = Fmt(is_distance(c) ? 1000.0 * v.get<double>() : (c == "volume" ? 1e6 * v.get<double>() : v.get<double>()), 4);
      else if (!v.is_number_float())
        cell = Cell(v);
      html << "<td>" << Html(cell) << "</td>";
    }
    html << "</tr>";
  }
  html << "</table><p>volume in cm&sup3;; full columns in metrics.csv / metrics.json.</p>";

  // Grasps planned on the sphere methods' surfaces, scored on the object.
  bool any_grasp = false;
  for (const auto& e : results) any_grasp = any_grasp || e.metrics.contains("grasp_status");
  if (any_grasp) {
    html << "<h2>Grasps on the reconstruction and on the object</h2><p>The default planner (as fvg-plan: the "
            "compression replayed toward the surface, objective "
         << Html(results.empty() ? std::string() : Cell(results.front().metrics.value("grasp_objective", Json())))
         << ") on each sphere method's surface; with a ground-truth mesh every contact is moved onto the nearest true "
            "point with the true normal there: <i>gt_max_gap</i> is the largest contact gap to the object (mm), "
            "<i>on air</i> the fingertips more than 3 mm outside it, epsilon and force closure are recomputed "
            "there with the same torque origin and scale.</p><table><tr>";
    const std::vector<std::string> grasp_shown{"dataset", "method", "grasp_status", "grasp_cei_deg", "grasp_eegi_deg",
                                               "grasp_epsilon", "grasp_force_closure", "grasp_gt_epsilon",
                                               "grasp_gt_force_closure", "grasp_gt_max_gap_mm", "grasp_gt_on_air"};
    for (const auto& c : grasp_shown) html << "<th>" << c << "</th>";
    html << "</tr>";
    for (const auto& e : results) {
      if (!e.metrics.contains("grasp_status")) continue;
      html << "<tr>";
      for (const auto& c : grasp_shown) {
        const Json& v = e.metrics.contains(c) ? e.metrics[c] : Json();
        html << "<td>" << Html(v.is_number_float() ? (std::isfinite(v.get<double>()) ? Fmt(v.get<double>(), 4) : "") : Cell(v))
             << "</td>";
      }
      html << "</tr>";
    }
    html << "</table>";
  }

  html << "<h2>Accuracy against time</h2>";
  WriteImageAtomic(out / "figures" / "chamfer_vs_time.png",
                   ScatterPlot("symmetric Chamfer distance vs time", "Chamfer (mm)", results, "chamfer", 1000.0));
  WriteImageAtomic(out / "figures" / "siliou_vs_time.png",
                   ScatterPlot("held-out silhouette IoU vs time", "IoU", results, "sil_iou_kfold", 1.0));
  html << "<img src=\"figures/chamfer_vs_time.png\"><img src=\"figures/siliou_vs_time.png\">";
  html << "<h2>Error distributions and results</h2>";
  for (const EvalInputs* in : inputs) {
    std::vector<const MethodEvaluation*> evs;
    for (const auto& e : results)
      if (e.dataset == in->name) evs.push_back(&e);
    html << "<h3>" << Html(in->name) << "</h3>";
    if (in->has_truth) {
      const std::string f = "figures/dist_" + Safe(in->name) + ".png";
      WriteImageAtomic(out / f, DistancePlot(in->name + ": result to ground truth", evs));
      html << "<img src=\"" << f << "\"><br>";
    } else {
      html << "<p>No ground-truth mesh: only silhouette IoU and the distance to the exact hull.</p>";
    }
    for (const auto* e : evs) {
      if (e->result.empty() || in->cameras.empty()) continue;
      const std::string f = "figures/result_" + Safe(in->name) + "_" + Safe(e->method) + ".png";
      WriteImageAtomic(out / f, ResultPicture(e->result, in->cameras[0]));
      html << "<figure style=\"display:inline-block\"><img src=\"" << f << "\"><figcaption>" << Html(e->method)
           << "</figcaption></figure>";
    }
  }
  html << "</body></html>\n";
  WriteFileAtomic(out / "report.html", html.str());
}

}  // namespace fvg
