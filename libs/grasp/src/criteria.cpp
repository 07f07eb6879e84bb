#include "fvg/grasp/criteria.h"

#include <cmath>
#include <limits>

#include "fvg/grasp/planner.h"
#include "neighbour_search.h"

namespace fvg {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The worst value over the contacts (max or min), ignoring contacts where it was not measured.
template <class F>
double WorstContact(const Grasp& g, F&& value, bool largest) {
  double worst = kNaN;
  for (const auto& c : g.contacts) {
    const double v = value(c);
    if (std::isnan(v)) continue;
    if (std::isnan(worst) || (largest ? v > worst : v < worst)) worst = v;
  }
  return worst;
}

bool Always(const LocalPlannerOptions&, const HandModel&) { return true; }
bool LinksChecked(const LocalPlannerOptions& o, const HandModel& hand) {
  if (!o.check_link_collisions) return false;
  for (const auto& f : hand.fingers)
    if (f.link_radius > 0.0) return true;
  return false;
}

using C = GraspContact;
using S = CriterionScope;
using T = CriterionTest;
using X = internal::CriterionContext;

const std::array<GraspCriterion, kDiscardReasonCount> kCriteria = {{
    {DiscardReason::kLostPoint, S::kContact, T::kAtMost, "lost_point", "contacts on lost grid points", "",
     [](const LocalPlannerOptions&) { return 0.0; }, Always,
     [](const Grasp& g) {
       double lost = 0;
       for (const auto& c : g.contacts) lost += c.lost;
       return lost;
     },
     [](X& x) { return x.contact().lost ? 1.0 : 0.0; }},
    {DiscardReason::kBelowMinHeight, S::kContact, T::kAtLeast, "below_min_height", "lowest contact height (world z)",
     "m", [](const LocalPlannerOptions& o) { return o.min_contact_height; },
     [](const LocalPlannerOptions& o, const HandModel&) { return std::isfinite(o.min_contact_height); },
     [](const Grasp& g) { return WorstContact(g, [](const C& c) { return c.position.z(); }, false); },
     [](X& x) { return x.contact().position.z(); }},
    {DiscardReason::kUnreachable, S::kContact, T::kBelow, "unreachable", "largest CLIK position error", "m",
     [](const LocalPlannerOptions& o) { return o.ik.tolerance; }, Always,
     [](const Grasp& g) { return WorstContact(g, [](const C& c) { return c.ik_error; }, true); },
     [](X& x) {
       x.SolveIk();
       return x.contact().ik_error;
     }},
    {DiscardReason::kJointLimits, S::kContact, T::kAtMost, "joint_limits", "largest excess over a joint limit", "rad",
     [](const LocalPlannerOptions&) { return 1e-9; }, Always,
     [](const Grasp& g) { return WorstContact(g, [](const C& c) { return c.joint_limit_excess; }, true); },
     [](X& x) { return x.contact().joint_limit_excess = x.JointLimitExcess(); }},
    {DiscardReason::kFingerCondition, S::kContact, T::kAtMost, "finger_condition",
     "largest finger Jacobian condition number", "", [](const LocalPlannerOptions& o) { return o.max_finger_condition; },
     Always, [](const Grasp& g) { return WorstContact(g, [](const C& c) { return c.finger_condition; }, true); },
     [](X& x) {
       x.FingerJacobian();
       return x.contact().condition;
     }},
    {DiscardReason::kApproachSide, S::kContact, T::kAbove, "approach_side",
     "smallest height of the last joint above the contact's tangent plane", "m",
     [](const LocalPlannerOptions&) { return 0.0; },
     [](const LocalPlannerOptions& o, const HandModel&) { return o.require_outside_approach; },
     [](const Grasp& g) { return WorstContact(g, [](const C& c) { return c.approach_clearance; }, false); },
     [](X& x) { return x.contact().approach_clearance = x.ApproachClearance(); }},
    {DiscardReason::kLinkSurface, S::kContact, T::kAtLeast, "link_surface",
     "smallest clearance of a link (capsule, fingertip pad excepted) to the surface points (minus the depth of "
     "the palm, where every link chain starts, when it is inside the surface)", "m",
     [](const LocalPlannerOptions&) { return 0.0; }, LinksChecked,
     [](const Grasp& g) { return WorstContact(g, [](const C& c) { return c.link_surface_clearance; }, false); },
     [](X& x) { return x.links_checked() ? x.contact().link_surface_clearance = x.LinkSurfaceClearance() : kNaN; }},
    {DiscardReason::kSafetyDistance, S::kCombination, T::kAtLeast, "safety_distance",
     "smallest distance between two fingertips", "m", [](const LocalPlannerOptions& o) { return o.safety_distance; },
     Always, [](const Grasp& g) { return g.min_fingertip_distance; },
     [](X& x) { return x.combination().min_fingertip_distance = x.MinFingertipDistance(); }},
    {DiscardReason::kLinkCollision, S::kCombination, T::kAtLeast, "link_collision",
     "smallest clearance between two fingers' links (capsules)", "m", [](const LocalPlannerOptions&) { return 0.0; },
     LinksChecked, [](const Grasp& g) { return g.link_clearance; },
     [](X& x) { return x.links_checked() ? x.combination().link_clearance = x.LinkClearance() : kNaN; }},
    {DiscardReason::kHandCondition, S::kCombination, T::kAtMost, "hand_condition", "hand Jacobian condition number", "",
     [](const LocalPlannerOptions& o) { return o.max_hand_condition; }, Always,
     [](const Grasp& g) { return g.hand_condition; },
     [](X& x) { return x.combination().hand_condition = x.HandCondition(); }},
    {DiscardReason::kDegenerate, S::kCombination, T::kAtMost, "degenerate", "contacts collinear (1) or not (0)", "",
     [](const LocalPlannerOptions&) { return 0.0; }, Always,
     [](const Grasp& g) { return g.geometry.degenerate ? 1.0 : 0.0; },
     [](X& x) { return x.GripPlane().degenerate ? 1.0 : 0.0; }},
    {DiscardReason::kCei, S::kCombination, T::kAtMost, "cei", "coplanarity error index CEI", "deg",
     [](const LocalPlannerOptions& o) { return o.max_cei_deg; }, Always, [](const Grasp& g) { return g.geometry.cei_deg; },
     [](X& x) { return x.combination().geometry.cei_deg; }},
    {DiscardReason::kEegi, S::kCombination, T::kAtMost, "eegi", "equilateral error grasp index EEGI", "deg",
     [](const LocalPlannerOptions& o) { return o.max_eegi_deg; }, Always,
     [](const Grasp& g) { return g.geometry.eegi_deg; },
     [](X& x) { return x.combination().geometry.eegi_deg; }},
    {DiscardReason::kUnboundedPrism, S::kCombination, T::kAtMost, "unbounded_prism",
     "outer polygon unbounded (1) or not (0)", "", [](const LocalPlannerOptions&) { return 0.0; }, Always,
     [](const Grasp& g) { return g.geometry.prism_bounded ? 0.0 : 1.0; },
     [](X& x) { return x.OuterPolygon().prism_bounded ? 0.0 : 1.0; }},
}};

}  // namespace

const char* ToString(DiscardReason reason) {
  const int i = static_cast<int>(reason);
  return i >= 0 && i < kDiscardReasonCount ? kCriteria[i].name : "unknown";
}

bool GraspCriterion::Passes(double value, double limit) const {
  switch (test) {
    case CriterionTest::kAtMost: return value <= limit;
    case CriterionTest::kBelow: return value < limit;
    case CriterionTest::kAtLeast: return value >= limit;
    case CriterionTest::kAbove: return value > limit;
  }
  return false;
}

const std::array<GraspCriterion, kDiscardReasonCount>& GraspCriteria() {
  static_assert(kCriteria.size() == static_cast<std::size_t>(kDiscardReasonCount));
  return kCriteria;
}

const GraspCriterion& CriterionFor(DiscardReason reason) { return kCriteria.at(static_cast<int>(reason)); }

void DiscardCounts::Merge(const DiscardCounts& other) {
  for (std::size_t i = 0; i < by_reason.size(); ++i) by_reason[i] += other.by_reason[i];
  passed += other.passed;
  evaluated += other.evaluated;
}

std::optional<DiscardReason> FirstFailedCriterion(const Grasp& grasp, const LocalPlannerOptions& options,
                                                  const HandModel& hand) {
  for (const GraspCriterion& c : kCriteria) {
    if (!c.enabled(options, hand)) continue;
    if (!c.Passes(c.recorded(grasp), c.threshold(options))) return c.reason;
  }
  return std::nullopt;
}

}  // namespace fvg
