#include "fvg/hull/hull_input.h"

#include <cmath>
#include <string>

#include "fvg/core/error.h"
#include "fvg/core/json.h"

namespace fvg {
namespace {

constexpr const char* kFormat = "fvg-exact-hull-input";

double Number(const Json& j, const std::string& where) {
  if (!j.is_number()) throw Error(where + ": expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw Error(where + ": not a finite number");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> Numbers(const Json& j, const std::string& where) {
  if (!j.is_array() || j.size() != N) throw Error(where + ": expected an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int k = 0; k < N; ++k) v[k] = Number(j[k], where + "[" + std::to_string(k) + "]");
  return v;
}

}  // namespace

void WriteExactHullInput(const std::filesystem::path& path, const std::vector<ViewPolygons>& views, const AxisBox& box) {
  Json out;
  out["format"] = kFormat;
  out["version"] = 1;
  out["box"] = {{"min", {box.min.x(), box.min.y(), box.min.z()}}, {"max", {box.max.x(), box.max.y(), box.max.z()}}};
  Json jv = Json::array();
  for (const ViewPolygons& v : views) {
    const CameraIntrinsics& k = v.camera.intrinsics;
    const Eigen::Quaterniond& q = v.camera.cam_from_world.rotation;
    const Eigen::Vector3d& t = v.camera.cam_from_world.translation;
    Json view;
    view["width"] = k.width;
    view["height"] = k.height;
    view["fx"] = k.fx;
    view["fy"] = k.fy;
    view["cx"] = k.cx;
    view["cy"] = k.cy;
    view["cam_from_world"] = {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}, {"translation", {t.x(), t.y(), t.z()}}};
    const Eigen::Matrix<double, 3, 4> P = v.camera.ProjectionMatrix();
    Json rows = Json::array();
    for (int r = 0; r < 3; ++r) rows.push_back({P(r, 0), P(r, 1), P(r, 2), P(r, 3)});
    view["projection"] = rows;
    view["inverted"] = v.inverted;
    view["touches_border"] = v.touches_border;
    Json polys = Json::array();
    for (const HullPolygon& p : v.polygons) {
      Json pts = Json::array();
      for (const Eigen::Vector2d& x : p.points) pts.push_back({x.x(), x.y()});
      polys.push_back({{"hole", p.is_hole}, {"points", pts}});
    }
    view["polygons"] = polys;
    jv.push_back(view);
  }
  out["views"] = jv;
  WriteJsonFile(path, out);
}

ExactHullInput ReadExactHullInput(const std::filesystem::path& path) {
  const Json in = ReadJsonFile(path);
  const std::string file = path.string();
  if (!in.is_object() || in.value("format", std::string()) != kFormat)
    throw Error(file + ": not an exact hull input file (\"format\": \"" + kFormat + "\" missing)");
  if (in.value("version", 0) != 1) throw Error(file + ": unsupported version (expected 1)");
  ExactHullInput r;
  const Json& box = RequireKey(in, "box", file);
  r.box.min = Numbers<3>(RequireKey(box, "min", file + ": box"), file + ": box.min");
  r.box.max = Numbers<3>(RequireKey(box, "max", file + ": box"), file + ": box.max");
  const Json& views = RequireKey(in, "views", file);
  if (!views.is_array()) throw Error(file + ": views: expected an array");
  for (std::size_t i = 0; i < views.size(); ++i) {
    const Json& jv = views[i];
    const std::string where = file + ": views[" + std::to_string(i) + "]";
    ViewPolygons v;
    CameraIntrinsics& k = v.camera.intrinsics;
    k.width = static_cast<int>(RequireNumber(jv, "width", where));
    k.height = static_cast<int>(RequireNumber(jv, "height", where));
    k.fx = RequireNumber(jv, "fx", where);
    k.fy = RequireNumber(jv, "fy", where);
    k.cx = RequireNumber(jv, "cx", where);
    k.cy = RequireNumber(jv, "cy", where);
    const Json& pose = RequireKey(jv, "cam_from_world", where);
    // The quaternion as written (no renormalisation: the same doubles give the same planes).
    const Eigen::Vector4d q = Numbers<4>(RequireKey(pose, "rotation_wxyz", where), where + ": rotation_wxyz");
    if (std::abs(q.norm() - 1.0) > 1e-6) throw Error(where + ": rotation_wxyz is not a unit quaternion");
    v.camera.cam_from_world.rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    v.camera.cam_from_world.translation = Numbers<3>(RequireKey(pose, "translation", where), where + ": translation");
    std::string why;
    if (!v.camera.IsValid(&why)) throw Error(where + ": invalid camera: " + why);
    v.inverted = jv.value("inverted", false);
    v.touches_border = jv.value("touches_border", true);
    const Json& polys = RequireKey(jv, "polygons", where);
    if (!polys.is_array()) throw Error(where + ": polygons: expected an array");
    for (std::size_t p = 0; p < polys.size(); ++p) {
      const std::string pw = where + ": polygons[" + std::to_string(p) + "]";
      HullPolygon hp;
      hp.is_hole = polys[p].value("hole", false);
      const Json& pts = RequireKey(polys[p], "points", pw);
      if (!pts.is_array() || pts.size() < 3) throw Error(pw + ": points: expected at least 3 points");
      for (std::size_t m = 0; m < pts.size(); ++m) hp.points.push_back(Numbers<2>(pts[m], pw + ": points[" + std::to_string(m) + "]"));
      v.polygons.push_back(std::move(hp));
    }
    r.views.push_back(std::move(v));
  }
  std::string why;
  if (!r.box.IsValid(&why)) throw Error(file + ": box: " + why);
  return r;
}

}  // namespace fvg
