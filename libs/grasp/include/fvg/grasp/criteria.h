#pragma once
// The criteria a grasp must pass (paper Section IV: local kinematic index, global kinematic
// index, CEI and EEGI; plus the project's approach-side and link-collision tests), as one list in
// evaluation order. A combination is rejected by the first criterion it fails; the planner and
// the global search count rejections by that reason, grasp.json lists every criterion of the
// reported grasp with its threshold and recorded value. The planner's neighbour search walks this
// list: each criterion's measure computes its value (sharing the IK, Jacobian, capsules and
// grip-plane geometry with the others), records it and is checked against its threshold.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace fvg {

struct LocalPlannerOptions;
struct Grasp;
struct HandModel;
namespace internal {
class CriterionContext;  // the neighbour search's contact or combination (neighbour_search.h)
}

// Why a combination was rejected; the enumerators are in evaluation order (GraspCriteria()).
enum class DiscardReason : int {
  // Contact criteria (one finger on one surface point; the local kinematic index and the link
  // test depend on nothing else, so they are evaluated once per point and finger).
  kLostPoint = 0,    // the contact's grid point is lost (no surface there)
  kBelowMinHeight,   // contact below min_contact_height (the table the object rests on)
  kUnreachable,      // local kinematic index: CLIK did not converge (out of reach)
  kJointLimits,      // local kinematic index: solution outside the joint limits
  kFingerCondition,  // local kinematic index: finger Jacobian condition too large
  kApproachSide,     // the last link would come from inside the surface (beyond the paper)
  kLinkSurface,      // a finger link (capsule) touches surface points (beyond the paper)
  // Combination criteria.
  kSafetyDistance,   // global kinematic index: two fingertips closer than the safety distance
  kLinkCollision,    // two fingers' links (capsules) intersect (beyond the paper)
  kHandCondition,    // global kinematic index: hand Jacobian condition too large
  kDegenerate,       // collinear contacts: no grip plane
  kCei,              // CEI above Phi_CEI
  kEegi,             // EEGI above Phi_EEGI (180 deg when a normal is along the grip-plane normal)
  kUnboundedPrism,   // the outer polygon is unbounded (normals within a half-plane)
  kCount
};
constexpr int kDiscardReasonCount = static_cast<int>(DiscardReason::kCount);
const char* ToString(DiscardReason reason);

enum class CriterionScope { kContact, kCombination };
// How the recorded value is compared with the threshold.
enum class CriterionTest { kAtMost, kBelow, kAtLeast, kAbove };

struct GraspCriterion {
  DiscardReason reason;
  CriterionScope scope;
  CriterionTest test;
  const char* name;  // ToString(reason): the key in discard counts and in grasp.json
  const char* what;  // what the recorded value is
  const char* unit;
  double (*threshold)(const LocalPlannerOptions&);
  // Off criteria are not evaluated (e.g. the approach side with require_outside_approach false).
  bool (*enabled)(const LocalPlannerOptions&, const HandModel&);
  // The value of a grasp the test is applied to (the worst contact for contact criteria).
  double (*recorded)(const Grasp&);
  // How the planner measures it on one contact or combination: computes the value, records it in
  // the contact's or combination's field (what `recorded` reads back from the Grasp) and returns
  // it; NaN when not measured (an off criterion that costs work).
  double (*measure)(internal::CriterionContext&);
  bool Passes(double value, double limit) const;
};

// Every criterion, in evaluation order (the order of DiscardReason).
const std::array<GraspCriterion, kDiscardReasonCount>& GraspCriteria();
const GraspCriterion& CriterionFor(DiscardReason reason);

struct DiscardCounts {
  std::array<long long, kDiscardReasonCount> by_reason{};
  long long passed = 0;     // passed every criterion (candidates for the objective)
  long long evaluated = 0;  // = passed + sum(by_reason)
  void Add(DiscardReason reason) { ++by_reason[static_cast<int>(reason)]; ++evaluated; }
  void AddPassed() { ++passed; ++evaluated; }
  void Merge(const DiscardCounts& other);
  long long operator[](DiscardReason reason) const { return by_reason[static_cast<int>(reason)]; }
};

// The first criterion `grasp` fails among the enabled ones (nullopt: it passes them all).
// grasp.json lists every criterion with its value and verdict (CriteriaToJson, grasp_json.h).
std::optional<DiscardReason> FirstFailedCriterion(const Grasp& grasp, const LocalPlannerOptions& options,
                                                  const HandModel& hand);

}  // namespace fvg
