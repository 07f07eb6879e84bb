// exact-hull: the exact polyhedral visual hull of the silhouettes' polygons (fvg/hull/exact_hull.h),
// cut by the cube around the bounding sphere.
#include "built_in.h"
#include "fvg/core/progress.h"
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/hull_json.h"
#include "fvg/hull/polygons.h"
#include "fvg/recon/sphere_setup.h"

namespace fvg::methods {
namespace {

ReconstructionStatus StatusOf(ExactHullStatus status) {
  switch (status) {
    case ExactHullStatus::kOk: return ReconstructionStatus::kOk;
    case ExactHullStatus::kOkAfterFallback: return ReconstructionStatus::kOkFallback;
    case ExactHullStatus::kEmpty: return ReconstructionStatus::kEmpty;
    case ExactHullStatus::kNotClosed: return ReconstructionStatus::kNotClosed;
    case ExactHullStatus::kFailed: return ReconstructionStatus::kFailed;
  }
  return ReconstructionStatus::kFailed;
}

class ExactHullMethod : public Reconstructor {
 public:
  ExactHullMethod() { hull_.num_threads = 0; }  // all hardware threads
  std::string Name() const override { return "exact-hull"; }
  std::string Description() const override { return "the exact polyhedral visual hull"; }
  std::array<int, 3> Colour() const override { return {60, 160, 40}; }
  Traits GetTraits() const override {
    Traits t;
    t.exact_visual_hull = true;
    t.slow = true;
    return t;
  }

  std::vector<MethodOption> Options() const override {
    return {{"threads", "Worker threads (0 = all cores): exact-hull and voxel", hull_.num_threads, {}, 0.0, {}, &limits::kThreads},
            {"exact-hull-algorithm", "exact-hull: viewing-edges | faces | corefinement (slower references)",
             ToString(hull_.algorithm), {"viewing-edges", "faces", "corefinement"}},
            {"exact-hull-fallback", "exact-hull with faces: the (slow) corefinement when the per-face mesh is not closed",
             hull_.fallback_to_corefinement},
            {"simplify-px", "exact-hull: polygon simplification tolerance (px; 0 = none)", polygons_.simplify_px, {}, 0.0},
            {"exact-hull-max-edges",
             "Skip exact-hull (status 'skipped') above this many polygon edges in all views (0 = no limit)", max_edges_,
             {}, 0.0}};
  }

  ReconstructionResult Run(const ReconstructionInput& input) const override {
    const Stopwatch watch;
    ReconstructionResult r;
    r.method = Name();
    r.is_mesh = true;
    SilhouettePolygonOptions po = polygons_;
    po.outside_image = input.hull_options.outside_image;
    std::vector<ViewPolygons> views;
    for (std::size_t i = 0; i < input.cameras.size(); ++i) views.push_back(PolygonsFromMask(input.cameras[i], input.masks[i], po));
    const double polygons_ms = watch.ElapsedMs();
    std::size_t edges = 0;
    for (const ViewPolygons& v : views) edges += v.NumEdges();
    r.details = {{"threads", hull_.num_threads}, {"polygons_ms", polygons_ms}, {"polygon_edges", edges}};
    if (max_edges_ > 0 && edges > static_cast<std::size_t>(max_edges_)) {
      r.time_ms = watch.ElapsedMs();
      r.status = ReconstructionStatus::kSkipped;
      r.message = "too slow to run here: " + std::to_string(views.size()) + " views with " + std::to_string(edges) +
                  " polygon edges > --exact-hull-max-edges " + std::to_string(max_edges_) +
                  " (time grows with edges x crossing segments)";
      return r;
    }
    ExactHullSummary s;
    r.mesh = ComputeExactVisualHull(views, HullBox(input), hull_, &s);
    r.time_ms = watch.ElapsedMs();
    r.status = StatusOf(s.status);
    r.message = s.message;
    r.details.update(ToJson(s));
    return r;
  }

 protected:
  void Set(const std::string& name, const Json& value) override {
    if (name == "threads") hull_.num_threads = value.get<int>();
    if (name == "exact-hull-algorithm") hull_.algorithm = ParseExactHullAlgorithm(value.get<std::string>());
    if (name == "exact-hull-fallback") hull_.fallback_to_corefinement = value.get<bool>();
    if (name == "simplify-px") polygons_.simplify_px = value.get<double>();
    if (name == "exact-hull-max-edges") max_edges_ = value.get<long long>();
  }
  bool Check(std::string* why) const override {
    std::string sub;
    if (!hull_.Check(&sub) || !polygons_.Check(&sub)) {
      if (why) *why = "exact hull options: " + sub;
      return false;
    }
    return true;
  }

 private:
  ExactHullOptions hull_;
  SilhouettePolygonOptions polygons_;
  long long max_edges_ = 0;  // 0 = no limit
};

}  // namespace

AxisBox HullBox(const ReconstructionInput& input) {
  const bool region = input.region_radius > 0.0;
  AxisBox box = AxisBox::AroundSphere(region ? input.region_center : input.center,
                                      region ? input.region_radius : input.radius);
  box.min = RaiseToSupportPlane(box.min, input.hull_options.support_plane);
  return box;
}

std::unique_ptr<Reconstructor> MakeExactHull() { return std::make_unique<ExactHullMethod>(); }

}  // namespace fvg::methods
