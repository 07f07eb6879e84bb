#include "fvg/core/json.h"

#include <algorithm>
#include <cmath>

#include "fvg/core/error.h"
#include "fvg/core/fs.h"
#include "fvg/core/limits.h"

namespace fvg {

Json ToJson(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }
Json ToJson(const Eigen::Vector2d& v) { return Json::array({v.x(), v.y()}); }
Json ToJson(const Rigid3d& pose) {
  const auto& q = pose.rotation;
  return {{"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}}, {"translation", ToJson(pose.translation)}};
}

Json ReadJsonFile(const std::filesystem::path& path) {
  const std::string text = ReadFile(path, limits::kJsonBytes);
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // nlohmann reports the byte offset; give the line too.
    const std::size_t offset = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n');
    throw Error(path.string() + ":" + std::to_string(line) + ": invalid JSON: " + e.what());
  } catch (const Json::exception& e) {  // e.g. out_of_range: "number overflow parsing '1e999'"
    throw Error(path.string() + ": invalid JSON: " + e.what());
  } catch (const std::bad_alloc&) {
    throw Error(path.string() + ": out of memory while parsing the JSON (" + std::to_string(text.size()) + " bytes)");
  }
}

void WriteJsonFile(const std::filesystem::path& path, const Json& json) {
  WriteFileAtomic(path, json.dump(2) + "\n");
}

const Json& RequireKey(const Json& object, const std::string& key, const std::string& where) {
  if (!object.is_object()) throw Error(where + ": expected an object");
  const auto it = object.find(key);
  if (it == object.end()) throw Error(where + ": missing key \"" + key + "\"");
  return *it;
}

double RequireNumber(const Json& object, const std::string& key, const std::string& where) {
  const Json& v = RequireKey(object, key, where);
  if (!v.is_number()) throw Error(where + ": \"" + key + "\" must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw Error(where + ": \"" + key + "\" is not finite");
  return d;
}

namespace {
template <int N>
Eigen::Matrix<double, N, 1> RequireArray(const Json& object, const std::string& key, const std::string& where) {
  const Json& v = RequireKey(object, key, where);
  if (!v.is_array() || v.size() != N)
    throw Error(where + ": \"" + key + "\" must be an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    // nlohmann writes NaN as null; report it as what it is.
    if (v[i].is_null()) throw Error(where + ": \"" + key + "\" holds NaN or null");
    if (!v[i].is_number()) throw Error(where + ": \"" + key + "\" must hold numbers");
    out[i] = v[i].get<double>();
    if (!std::isfinite(out[i])) throw Error(where + ": \"" + key + "\" is not finite");
  }
  return out;
}
}  // namespace

Eigen::Vector3d RequireVector3(const Json& object, const std::string& key, const std::string& where) {
  return RequireArray<3>(object, key, where);
}

Rigid3d RequirePose(const Json& object, const std::string& key, const std::string& where) {
  const Json& pose = RequireKey(object, key, where);
  const std::string here = where + ": " + key;
  const Eigen::Vector4d q = RequireArray<4>(pose, "rotation_wxyz", here);
  const Eigen::Vector3d t = RequireArray<3>(pose, "translation", here);
  if (t.cwiseAbs().maxCoeff() > kMaxCoordinate)
    throw Error(here + ": translation is beyond " + std::to_string(static_cast<long long>(kMaxCoordinate)) +
                " (the largest coordinate fvg accepts)");
  if (std::abs(q.norm() - 1.0) > 1e-6)
    throw Error(here + ": rotation_wxyz is not a unit quaternion (norm " + std::to_string(q.norm()) +
                "), so it is not a rotation");
  return Rigid3d(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized(), t);
}

}  // namespace fvg
