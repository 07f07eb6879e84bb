// voxel: voxel carving of the cube around the bounding sphere with the sphere methods' point test
// (fvg/hull/voxel_carving.h).
#include "built_in.h"
#include "fvg/core/progress.h"
#include "fvg/hull/hull_json.h"
#include "fvg/hull/voxel_carving.h"

namespace fvg::methods {
namespace {

class VoxelCarvingMethod : public Reconstructor {
 public:
  std::string Name() const override { return "voxel"; }
  std::string Description() const override { return "voxel carving"; }
  std::array<int, 3> Colour() const override { return {200, 80, 40}; }

  std::vector<MethodOption> Options() const override {
    return {{"threads", "Worker threads (0 = all cores): exact-hull and voxel", voxel_.num_threads, {}, 0.0, {}, &limits::kThreads},
            {"voxel-resolution", "voxel: grid points along the box's longest side", voxel_.resolution, {}, 4.0, 1024.0}};
  }

  ReconstructionResult Run(const ReconstructionInput& input) const override {
    const Stopwatch watch;
    ReconstructionResult r;
    r.method = Name();
    r.is_mesh = true;
    VoxelCarvingSummary s;
    r.mesh = CarveVoxels(*input.Hull(), HullBox(input), voxel_, &s);
    r.time_ms = watch.ElapsedMs();
    r.message = s.message;
    r.status = r.mesh.empty() ? ReconstructionStatus::kEmpty
                              : (s.closed ? ReconstructionStatus::kOk : ReconstructionStatus::kNotClosed);
    r.details = ToJson(s);
    r.details.update({{"threads", voxel_.num_threads}, {"voxel_resolution", voxel_.resolution}});
    return r;
  }

 protected:
  void Set(const std::string& name, const Json& value) override {
    if (name == "threads") voxel_.num_threads = value.get<int>();
    if (name == "voxel-resolution") voxel_.resolution = value.get<int>();
  }
  bool Check(std::string* why) const override {
    std::string sub;
    if (voxel_.Check(&sub)) return true;
    if (why) *why = "voxel carving options: " + sub;
    return false;
  }

 private:
  VoxelCarvingOptions voxel_;
};

}  // namespace

std::unique_ptr<Reconstructor> MakeVoxelCarving() { return std::make_unique<VoxelCarvingMethod>(); }

}  // namespace fvg::methods
