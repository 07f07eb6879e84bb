// sphere and sphere-paper: sphere compression (fvg/recon/sphere_compression.h), with further
// centres for hulls that are not star-shaped (fvg/recon/multi_center.h).
#include <algorithm>

#include "built_in.h"
#include "fvg/core/demand.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/recon/multi_center.h"
#include "fvg/recon/surface_io.h"

namespace fvg::methods {
namespace {

// The centres' compression, step by step.
class SphereRun : public ProgressiveReconstruction {
 public:
  SphereRun(const ReconstructionInput& input, const SphereCompressionOptions& compression,
            const CoverageOptions& coverage)
      : compression_options_(compression),
        coverage_(coverage),
        run_(input.Hull(), input.center, input.radius, compression, coverage) {}

  bool Done() const override { return run_.Done(); }
  void Step() override { run_.Step(); }
  std::shared_ptr<const SurfaceSnapshot> Snapshot() const override { return run_.Snapshot(); }
  // Progress in centres (at most max_centers; usually far fewer are needed).
  Progress Now() const override {
    const MultiCenterSummary& s = run_.Summary();
    const std::size_t max_centers = static_cast<std::size_t>(coverage_.max_centers);
    return {std::min(s.centers.size(), max_centers - 1), max_centers,
            "centres, iteration " + std::to_string(s.iterations), "centres"};
  }

  ReconstructionResult Finish() override {
    FVG_DEMAND(run_.Done(), "Finish() before the compression is done");
    ReconstructionResult r;
    r.method = ToString(compression_options_.mode);
    const auto snapshot = run_.Snapshot();
    r.snapshot = snapshot;
    for (std::size_t i = 0; i < snapshot->positions.size(); ++i) {
      if (snapshot->states[i] != PointState::kFixed) continue;
      r.points.push_back(snapshot->positions[i]);
      if (snapshot->normals.size() == snapshot->positions.size()) r.normals.push_back(snapshot->normals[i]);
    }
    if (r.normals.size() != r.points.size()) r.normals.clear();
    // The points meshed on their grid: a closed mesh when no point is lost (a volume).
    SurfaceMeshSummary mesh;
    r.mesh = SnapshotToMesh(*snapshot, &mesh);
    const MultiCenterSummary& s = run_.Summary();
    const SphereCompressionSummary& main = run_.MainSummary();
    r.time_ms = s.time_ms;
    r.message = s.message;
    r.status = r.points.empty() ? ReconstructionStatus::kEmpty : ReconstructionStatus::kOk;
    r.details = {{"compression_time_ms", s.time_ms},
                 {"main_compression_time_ms", main.time_ms},
                 {"coverage_time_ms", s.classify_ms},
                 {"points_fixed", s.points_fixed},
                 {"points_lost", s.points_lost},
                 {"lost_fraction", s.lost_fraction},
                 {"points_lost_why", s.ToJson()["points_lost_why"]},
                 {"points_unfinished", s.points_moving},
                 {"points_total", s.points_total},
                 {"main_rays", s.main_rays},
                 {"centers", s.ToJson()["centers"]},
                 {"ns_requested", compression_options_.ns},
                 {"grid_resolution", run_.GridResolution()},
                 {"iterations", s.iterations},
                 {"projections_tested", s.projections_tested},
                 {"termination", ToString(s.termination)},
                 {"tolerance_px", compression_options_.tolerance_px},
                 {"steps", compression_options_.steps},
                 {"surface_mesh", mesh.ToJson()}};
    return r;
  }

 private:
  SphereCompressionOptions compression_options_;
  CoverageOptions coverage_;
  MultiCenterCompression run_;
};

class SphereCompressionMethod : public Reconstructor {
 public:
  explicit SphereCompressionMethod(CompressionMode mode) { compression_.mode = mode; }
  std::string Name() const override { return ToString(compression_.mode); }
  std::string Description() const override {
    return compression_.mode == CompressionMode::kFast ? "sphere compression, fast mode"
                                                       : "sphere compression as in the paper, the reference";
  }
  std::array<int, 3> Colour() const override {
    return compression_.mode == CompressionMode::kFast ? std::array<int, 3>{40, 40, 220} : std::array<int, 3>{40, 160, 240};
  }
  Traits GetTraits() const override {
    Traits t;
    t.progressive = true;
    return t;
  }

  std::vector<MethodOption> Options() const override {
    std::vector<MethodOption> options{
        {"ns", "Sphere points (cube-sphere grid of 6 N^2 points, N = round(sqrt(ns/6)))", compression_.ns, {}, 6.0, {},
         &limits::kSpherePoints},
        {"tolerance-px", "Accuracy along each ray, pixel-equivalents", compression_.tolerance_px},
        {"max-iterations", "Safety stop", compression_.max_iterations},
        {"max-centers",
         "Sphere methods: centres at most, for hulls that are not star-shaped around one (0 = plain compression from "
         "the main centre, no visibility test)",
         coverage_.enabled ? coverage_.max_centers : 0, {}, 0.0, 64.0}};
    if (compression_.mode == CompressionMode::kPaper)
      options.insert(options.begin() + 2,
                     MethodOption{"steps", "sphere-paper: coarse step = distance to the centre / steps", compression_.steps});
    return options;
  }

  ReconstructionResult Run(const ReconstructionInput& input) const override {
    const Stopwatch watch;
    const std::unique_ptr<ProgressiveReconstruction> run = Start(input);
    while (!run->Done()) run->Step();
    ReconstructionResult r = run->Finish();
    r.time_ms = watch.ElapsedMs();  // with the point test's tables when Start built them
    return r;
  }

  std::unique_ptr<ProgressiveReconstruction> Start(const ReconstructionInput& input) const override {
    return std::make_unique<SphereRun>(input, compression_, coverage_);
  }

 protected:
  void Set(const std::string& name, const Json& value) override {
    if (name == "ns") compression_.ns = value.get<int>();
    if (name == "tolerance-px") compression_.tolerance_px = value.get<double>();
    if (name == "steps") compression_.steps = value.get<int>();
    if (name == "max-iterations") compression_.max_iterations = value.get<int>();
    if (name == "max-centers") {
      coverage_.enabled = value.get<int>() > 0;
      coverage_.max_centers = std::max(1, value.get<int>());
    }
  }
  bool Check(std::string* why) const override {
    std::string sub;
    if (!compression_.Check(&sub)) {
      if (why) *why = "sphere compression options: " + sub;
      return false;
    }
    if (coverage_.Check(&sub)) return true;
    if (why) *why = "coverage options: " + sub;
    return false;
  }

 private:
  SphereCompressionOptions compression_;
  CoverageOptions coverage_;
};

}  // namespace

std::unique_ptr<Reconstructor> MakeSphereCompression(CompressionMode mode) {
  return std::make_unique<SphereCompressionMethod>(mode);
}

}  // namespace fvg::methods
