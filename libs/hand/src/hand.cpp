#include "fvg/hand/hand.h"

#include <cmath>
#include <sstream>

#include "fvg/core/error.h"

namespace fvg {
namespace {

constexpr double kDeg = M_PI / 180.0;
// The default finger's collision model (docs/hand.md): links 1.6 cm thick, a 2 cm fingertip pad.
constexpr double kDefaultLinkRadius = 0.008;
constexpr double kDefaultTipLength = 0.02;

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

double NumberAt(const Json& object, const std::string& key, const std::string& where) {
  const auto it = object.find(key);
  Require(it != object.end(), where + ": missing key \"" + key + "\"");
  Require(it->is_number(), where + ": \"" + key + "\" must be a number");
  const double value = it->get<double>();
  Require(std::isfinite(value), where + ": \"" + key + "\" is not finite");
  return value;
}

Eigen::Vector3d Vector3At(const Json& object, const std::string& key, const std::string& where) {
  const auto it = object.find(key);
  Require(it != object.end(), where + ": missing key \"" + key + "\"");
  Require(it->is_array() && it->size() == 3, where + ": \"" + key + "\" must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    Require((*it)[i].is_number(), where + ": \"" + key + "\" must be an array of 3 numbers");
    v[i] = (*it)[i].get<double>();
  }
  Require(Finite(v), where + ": \"" + key + "\" is not finite");
  return v;
}

// An optional string member: its default when absent, an error naming the key when not a string.
std::string StringAt(const Json& object, const std::string& key, const std::string& fallback, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end()) return fallback;
  Require(it->is_string(), where + ": \"" + key + "\" must be a string");
  return it->get<std::string>();
}

Json Vec(const Eigen::Vector3d& v) { return Json::array({v.x(), v.y(), v.z()}); }

// Base frame from "azimuth_deg"/"radius"/"height": x radial outward, y tangential, z = palm z.
Rigid3d BaseFromAzimuth(double azimuth, double radius, double height) {
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(azimuth, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3d(Eigen::Quaterniond(rotation),
                 Eigen::Vector3d(radius * std::cos(azimuth), radius * std::sin(azimuth), height));
}

FingerModel MakeDefaultFinger(const std::string& name, double azimuth) {
  FingerModel finger;
  finger.name = name;
  finger.palm_from_base = BaseFromAzimuth(azimuth, 0.04, 0.0);
  // Abduction about the radial axis swings the fingertip sideways; proximal and distal joints
  // about the tangential axis bend the finger in its radial plane (a TriFinger-like chain).
  finger.joints = {
      {"abduction", Eigen::Vector3d(0, 0, 0), Eigen::Vector3d::UnitX(), -60 * kDeg, 60 * kDeg},
      {"proximal", Eigen::Vector3d(0, 0, -0.02), Eigen::Vector3d::UnitY(), -100 * kDeg, 60 * kDeg},
      {"distal", Eigen::Vector3d(0, 0, -0.13), Eigen::Vector3d::UnitY(), 0 * kDeg, 170 * kDeg},
  };
  finger.tip = Eigen::Vector3d(0, 0, -0.13);
  finger.rest = Eigen::Vector3d(0, -30 * kDeg, 70 * kDeg);
  finger.link_radius = kDefaultLinkRadius;
  finger.tip_length = kDefaultTipLength;
  return finger;
}

}  // namespace

std::vector<double> FingerModel::LinkLengths() const {
  std::vector<double> lengths;
  for (std::size_t i = 1; i < joints.size(); ++i) lengths.push_back(joints[i].origin.norm());
  lengths.push_back(tip.norm());
  return lengths;
}

double FingerModel::Reach() const {
  double reach = 0.0;
  for (double l : LinkLengths()) reach += l;
  return reach;
}

bool FingerModel::WithinLimits(const Eigen::VectorXd& q, double tolerance) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (q[i] < joints[i].lower - tolerance || q[i] > joints[i].upper + tolerance) return false;
  }
  return true;
}

int HandModel::total_dof() const {
  int dof = 0;
  for (const auto& f : fingers) dof += f.dof();
  return dof;
}

bool HandModel::Check(std::string* why) const {
  auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (fingers.size() < 2) return fail("a hand needs at least 2 fingers");
  for (const auto& f : fingers) {
    const std::string where = "finger \"" + f.name + "\"";
    if (f.joints.empty()) return fail(where + " has no joints");
    std::string pose_why;
    if (!f.palm_from_base.IsValid(&pose_why)) return fail(where + ": base pose " + pose_why);
    for (const auto& j : f.joints) {
      if (!Finite(j.origin) || !Finite(j.axis)) return fail(where + ", joint \"" + j.name + "\": not finite");
      if (std::abs(j.axis.norm() - 1.0) > 1e-6) return fail(where + ", joint \"" + j.name + "\": axis is not unit");
      if (!(j.lower < j.upper)) return fail(where + ", joint \"" + j.name + "\": lower limit must be below upper");
    }
    if (!Finite(f.tip) || f.tip.norm() <= 0.0) return fail(where + ": fingertip offset must be non-zero");
    if (!(f.link_radius >= 0.0) || !std::isfinite(f.link_radius)) return fail(where + ": link_radius must be >= 0");
    if (!(f.tip_length >= 0.0 && f.tip_length <= f.tip.norm()))
      return fail(where + ": tip_length must be in [0, the distal link's length]");
    if (f.rest.size() != f.dof()) return fail(where + ": rest configuration has the wrong size");
    if (!f.WithinLimits(f.rest)) return fail(where + ": rest configuration is outside the joint limits");
  }
  return true;
}

HandModel ParseHandModel(const Json& json, const std::string& where) {
  Require(json.is_object(), where + ": a hand description must be a JSON object");
  if (json.contains("format")) {
    Require(json["format"] == "fvg-hand", where + ": \"format\" must be \"fvg-hand\"");
  }
  if (json.contains("version")) {
    Require(json["version"].is_number_integer() && json["version"].get<int>() == 1,
            where + ": unsupported \"version\" (this reader knows version 1)");
  }
  HandModel hand;
  hand.name = StringAt(json, "name", "hand", where);
  if (json.contains("palm")) {
    const Json& palm = json["palm"];
    Require(palm.is_object(), where + ": \"palm\" must be an object");
    if (palm.contains("radius")) hand.palm_radius = NumberAt(palm, "radius", where + ": palm");
  }
  const auto fingers_it = json.find("fingers");
  Require(fingers_it != json.end() && fingers_it->is_array(), where + ": missing array \"fingers\"");
  for (std::size_t fi = 0; fi < fingers_it->size(); ++fi) {
    const Json& fj = (*fingers_it)[fi];
    const std::string fwhere = where + ": fingers[" + std::to_string(fi) + "]";
    Require(fj.is_object(), fwhere + " must be an object");
    FingerModel finger;
    finger.name = StringAt(fj, "name", "finger_" + std::to_string(fi), fwhere);
    const auto base_it = fj.find("base");
    Require(base_it != fj.end() && base_it->is_object(), fwhere + ": missing object \"base\"");
    if (base_it->contains("rotation_wxyz")) {
      finger.palm_from_base = RequirePose(fj, "base", fwhere);
    } else {
      finger.palm_from_base = BaseFromAzimuth(NumberAt(*base_it, "azimuth_deg", fwhere + ".base") * kDeg,
                                              NumberAt(*base_it, "radius", fwhere + ".base"),
                                              base_it->contains("height") ? NumberAt(*base_it, "height", fwhere + ".base") : 0.0);
    }
    const auto joints_it = fj.find("joints");
    Require(joints_it != fj.end() && joints_it->is_array() && !joints_it->empty(),
            fwhere + ": missing non-empty array \"joints\"");
    for (std::size_t ji = 0; ji < joints_it->size(); ++ji) {
      const Json& jj = (*joints_it)[ji];
      const std::string jwhere = fwhere + ".joints[" + std::to_string(ji) + "]";
      Require(jj.is_object(), jwhere + " must be an object");
      RevoluteJoint joint;
      joint.name = StringAt(jj, "name", "joint_" + std::to_string(ji), jwhere);
      if (jj.contains("type")) Require(jj["type"] == "revolute", jwhere + ": only \"revolute\" joints are supported");
      joint.origin = jj.contains("origin") ? Vector3At(jj, "origin", jwhere) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d axis = Vector3At(jj, "axis", jwhere);
      Require(axis.norm() > 1e-12, jwhere + ": \"axis\" must be non-zero");
      joint.axis = axis.normalized();
      joint.lower = NumberAt(jj, "lower_deg", jwhere) * kDeg;
      joint.upper = NumberAt(jj, "upper_deg", jwhere) * kDeg;
      Require(joint.lower < joint.upper, jwhere + ": \"lower_deg\" must be below \"upper_deg\"");
      finger.joints.push_back(joint);
    }
    finger.tip = Vector3At(fj, "tip", fwhere);
    if (fj.contains("rest_deg")) {
      const Json& rest = fj["rest_deg"];
      Require(rest.is_array() && rest.size() == finger.joints.size(),
              fwhere + ": \"rest_deg\" must have one number per joint");
      finger.rest.resize(finger.dof());
      for (int i = 0; i < finger.dof(); ++i) {
        Require(rest[i].is_number(), fwhere + ": \"rest_deg\" must have one number per joint");
        finger.rest[i] = rest[i].get<double>() * kDeg;
      }
    } else {  // mid-range
      finger.rest.resize(finger.dof());
      for (int i = 0; i < finger.dof(); ++i) finger.rest[i] = 0.5 * (finger.joints[i].lower + finger.joints[i].upper);
    }
    if (fj.contains("collision")) {
      const Json& collision = fj["collision"];
      Require(collision.is_object(), fwhere + ": \"collision\" must be an object");
      if (collision.contains("link_radius")) finger.link_radius = NumberAt(collision, "link_radius", fwhere + ".collision");
      if (collision.contains("tip_length")) finger.tip_length = NumberAt(collision, "tip_length", fwhere + ".collision");
      Require(finger.link_radius >= 0.0, fwhere + ".collision: \"link_radius\" must be >= 0");
      Require(finger.tip_length >= 0.0 && finger.tip_length <= finger.tip.norm(),
              fwhere + ".collision: \"tip_length\" must be between 0 and the distal link's length");
    }
    hand.fingers.push_back(std::move(finger));
  }
  std::string why;
  Require(hand.Check(&why), where + ": ", why);
  return hand;
}

HandModel ReadHandModel(const std::filesystem::path& path) {
  return NameFailures(path.string(), [&] { return ParseHandModel(ReadJsonFile(path), path.string()); });
}

Json HandModelToJson(const HandModel& hand) {
  Json json = {{"format", "fvg-hand"}, {"version", 1}, {"name", hand.name},
               {"palm", {{"radius", hand.palm_radius}}}};
  Json fingers = Json::array();
  for (const auto& f : hand.fingers) {
    Json joints = Json::array();
    for (const auto& j : f.joints) {
      joints.push_back({{"name", j.name}, {"type", "revolute"}, {"origin", Vec(j.origin)},
                        {"axis", Vec(j.axis)}, {"lower_deg", j.lower / kDeg}, {"upper_deg", j.upper / kDeg}});
    }
    Json rest = Json::array();
    for (int i = 0; i < f.rest.size(); ++i) rest.push_back(f.rest[i] / kDeg);
    fingers.push_back({{"name", f.name}, {"base", ToJson(f.palm_from_base)}, {"joints", joints},
                       {"tip", Vec(f.tip)}, {"rest_deg", rest},
                       {"collision", {{"link_radius", f.link_radius}, {"tip_length", f.tip_length}}}});
  }
  json["fingers"] = fingers;
  return json;
}

HandModel MakeSymmetricHand(int finger_count) {
  Require(finger_count >= 2, "MakeSymmetricHand: at least 2 fingers");
  HandModel hand;
  hand.name = finger_count == 3 ? "trifinger-like" : "symmetric-" + std::to_string(finger_count);
  hand.palm_radius = 0.05;
  for (int i = 0; i < finger_count; ++i) {
    hand.fingers.push_back(MakeDefaultFinger("finger_" + std::to_string(i), 2.0 * M_PI * i / finger_count));
  }
  return hand;
}

HandModel MakeTriFingerHand() { return MakeSymmetricHand(3); }

}  // namespace fvg
