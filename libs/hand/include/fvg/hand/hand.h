#pragma once
// A multi-finger hand (docs/hand.md): a palm whose pose the arm sets and fingers that are
// serial chains of revolute joints ending in a point fingertip. Read from a JSON description
// (docs/hand.md: format and why JSON rather than URDF).
//
// Frames. palm: origin at the palm centre, z = palm normal pointing away from the object
// (the fingers hang along -z), x toward finger 0 for the shipped hands. Each finger has a base
// frame (palm_from_base). Along the chain, joint i sits at `origin` (a translation expressed in
// the frame after joint i-1, i.e. the previous link) and rotates by q_i about `axis` (unit, in
// that same frame); the fingertip is at `tip` in the frame after the last joint. This is URDF's
// convention for revolute joints with zero rpy.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "fvg/core/json.h"
#include "fvg/core/rigid3.h"

namespace fvg {

struct RevoluteJoint {
  std::string name;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // from the previous link frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit, in the previous link frame
  double lower = -M_PI;                              // radians
  double upper = M_PI;                               // radians
};

struct FingerModel {
  std::string name;
  Rigid3d palm_from_base;
  std::vector<RevoluteJoint> joints;
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();  // fingertip in the last link frame
  Eigen::VectorXd rest;                           // seed configuration for IK (radians)
  // Collision model: every link (the segment between successive joints, and from the last joint
  // to the tip) is a capsule of this radius (metres; 0: links are not checked). The last
  // `tip_length` metres of the distal link are the fingertip pad that touches the object, so the
  // surface is not tested there (fingers are still tested against each other along the whole
  // link).
  double link_radius = 0.0;
  double tip_length = 0.0;

  int dof() const { return static_cast<int>(joints.size()); }
  // Link lengths: |origin| of joints 1..n-1 and |tip| (the distances between successive joints).
  std::vector<double> LinkLengths() const;
  // Sum of the link lengths: no fingertip is farther than this from the first joint.
  double Reach() const;
  bool WithinLimits(const Eigen::VectorXd& q, double tolerance = 1e-9) const;
};

struct HandModel {
  std::string name;
  double palm_radius = 0.0;  // informative (figures); the planner models fingertips only
  std::vector<FingerModel> fingers;

  int finger_count() const { return static_cast<int>(fingers.size()); }
  int total_dof() const;
  // Structural validity: at least 2 fingers, each with >= 1 joint, unit axes, lower < upper,
  // rest within limits, finite numbers, link_radius >= 0, 0 <= tip_length <= the distal link.
  bool Check(std::string* why = nullptr) const;
};

// Parses a hand description; `where` names the source in messages. Throws fvg::Error.
HandModel ParseHandModel(const Json& json, const std::string& where = "hand");
// Reads a hand file (JSON). Throws fvg::Error naming the file and what is wrong.
HandModel ReadHandModel(const std::filesystem::path& path);
Json HandModelToJson(const HandModel& hand);

// The default TriFinger-like hand built in code; datasets/hands/trifinger.json holds the same.
HandModel MakeTriFingerHand();
// The same design with `finger_count` fingers equally spaced around the palm (>= 2).
HandModel MakeSymmetricHand(int finger_count);

}  // namespace fvg
