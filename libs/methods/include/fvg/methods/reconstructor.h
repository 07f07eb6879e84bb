#pragma once
// Reconstruction methods behind one interface, and the registry every app takes them from
// (fvg-reconstruct, fvg-eval, fvg-run): a method is a Reconstructor with a name, a description,
// its options (with the options structs' defaults, settable from a command line or JSON) and
// Run(input) -> result. Methods that grow their surface step by step (the sphere methods) also
// give a ProgressiveReconstruction, which the pipeline's planner thread follows.
//
// Adding a method: one .cpp defining a Reconstructor and a registration (RegisterReconstructor,
// or one line in the built-in list of libs/methods/src/registry.cpp); its name and options then
// appear in every app's --method / --methods and flags (docs/architecture.md).
#include <Eigen/Core>
#include <array>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/json.h"
#include "fvg/core/limits.h"
#include "fvg/core/surface_producer.h"
#include "fvg/io/mesh_io.h"
#include "fvg/recon/visual_hull_test.h"

namespace fvg {

// How a run ended; every method maps its own outcome onto these.
enum class ReconstructionStatus {
  kOk,          // a usable result
  kOkFallback,  // usable, made by a fallback algorithm (the message says why)
  kNotClosed,   // a mesh with boundary or non-manifold edges (usable as a surface, no volume)
  kEmpty,       // nothing was reconstructed (the message says why)
  kSkipped,     // not run (e.g. above a size limit; the message says why)
  kFailed,      // the algorithm failed (the message says why)
  kError,       // the method threw (fvg-eval's error rows: the exception's message)
};
// "ok" | "ok-fallback" | "not-closed" | "empty" | "skipped" | "failed" | "error".
std::string ToString(ReconstructionStatus status);
// Ok, ok-fallback and not-closed results hold a surface; the others do not.
bool HasSurface(ReconstructionStatus status);

// What every method gets: the views and the verified bounding sphere (fvg/recon/sphere_setup.h).
struct ReconstructionInput {
  std::vector<Camera> cameras;
  std::vector<cv::Mat> masks;  // CV_8UC1, non-zero = object, one per camera
  // Outside-image policy, silhouette boundary, support plane: used by every method that tests
  // points against the silhouettes, and their outside-image policy by the polygon methods.
  VisualHullTestOptions hull_options;
  // The point test of these views with hull_options, when the caller has one (else Hull() builds it).
  std::shared_ptr<const VisualHullTest> hull;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // inside the hull: the compression centre
  double radius = 0.0;  // the start sphere around `center` (sphere methods)
  // A sphere known to hold the hull (SphereSetup::region): its cube, raised to the support
  // plane, bounds the hull methods (radius 0: the start sphere's).
  Eigen::Vector3d region_center = Eigen::Vector3d::Zero();
  double region_radius = 0.0;
  std::shared_ptr<const VisualHullTest> Hull() const;
};

// A run's result: a mesh (is_mesh), or oriented points (and, for the sphere methods, the points
// meshed on their grid in `mesh` and the final snapshot).
struct ReconstructionResult {
  std::string method;
  ReconstructionStatus status = ReconstructionStatus::kOk;
  std::string message;  // why it ended so, human readable
  bool is_mesh = false;
  TriangleMesh mesh;
  std::vector<Eigen::Vector3d> points, normals;  // normals: empty or one per point
  std::shared_ptr<const SurfaceSnapshot> snapshot;  // progressive methods: the final snapshot
  double time_ms = 0.0;
  // The method's own summary (fvg-reconstruct's summary.json holds these keys, fvg-eval's
  // metrics.json them under "details").
  Json details = Json::object();
  bool empty() const { return is_mesh ? mesh.empty() : points.empty(); }
};

// One option of a method: on a command line --<name>, in JSON the key <name>.
struct MethodOption {
  std::string name;   // "ns", "simplify-px"
  std::string help;
  Json value;         // current value; its type is the option's (boolean: a flag, integer, number, string)
  // (Defaults written out, so that {name, help, value} initialises the rest without a warning.)
  std::vector<std::string> choices = {};  // strings: the allowed values (empty: any)
  std::optional<double> min = {}, max = {};  // numbers: the allowed range
  const Limit* limit = nullptr;      // numbers: an upper end that is a resource limit (fvg/core/limits.h)
};

// A run in steps: Step() until Done(), Snapshot() at any time, then Finish() for the result
// (the same as Run gives).
class ProgressiveReconstruction : public SurfaceProducer {
 public:
  struct Progress {
    std::size_t done = 0, total = 1;  // units of work
    std::string note;                 // "centres, iteration 12"
    std::string unit = "steps";       // what done and total count (sphere methods: "centres")
  };
  virtual Progress Now() const = 0;
  virtual ReconstructionResult Finish() = 0;
};

class Reconstructor {
 public:
  virtual ~Reconstructor() = default;
  virtual std::string Name() const = 0;
  virtual std::string Description() const = 0;
  // Colour of the method in figures and reports (B, G, R in 0..255).
  virtual std::array<int, 3> Colour() const { return {120, 120, 120}; }
  // What callers decide by, so that none compares names.
  struct Traits {
    bool exact_visual_hull = false;  // the result is the exact visual hull: others are measured against it
    bool slow = false;               // repeated runs (fvg-eval's k-fold IoU) only on request
    bool progressive = false;        // Start() gives a ProgressiveReconstruction
  };
  virtual Traits GetTraits() const { return {}; }

  // Every option with its current value (at first the options structs' defaults).
  virtual std::vector<MethodOption> Options() const = 0;
  // Sets the options named in `values` (a JSON object; keys of other methods are ignored) and
  // checks the result: throws fvg::Error naming the option and, for a bad combination, in the
  // options struct's words.
  void Configure(const Json& values);

  // Throws fvg::Error on unusable input (a mask of the wrong size); an algorithm's own failure
  // is a status.
  virtual ReconstructionResult Run(const ReconstructionInput& input) const = 0;
  // Progressive methods: the run in steps (nullptr for the others). The input's views and
  // hull are copied or shared; `input` need not outlive the returned object.
  virtual std::unique_ptr<ProgressiveReconstruction> Start(const ReconstructionInput& input) const;

 protected:
  // One value of an option of Options(), already of its type, one of its choices, in range.
  virtual void Set(const std::string& name, const Json& value) = 0;
  // The whole set (the options structs' Check).
  virtual bool Check(std::string* why) const = 0;
};

using ReconstructorFactory = std::function<std::unique_ptr<Reconstructor>()>;

// Adds a method (the factory's product is named `name`); throws fvg::Error when the name is taken
// or when one of its options has the name of another method's option with another type or default.
void RegisterReconstructor(const std::string& name, ReconstructorFactory factory);
// The method an app runs when none is named: the paper's method in its fast mode.
inline constexpr const char* kDefaultReconstructor = "sphere";
// Registered names, built-in ones first: sphere, sphere-paper, exact-hull, voxel.
std::vector<std::string> ReconstructorNames();
bool HasReconstructor(const std::string& name);
// A new instance with default options; throws fvg::UsageError naming the known methods.
std::unique_ptr<Reconstructor> MakeReconstructor(const std::string& name);
// The same, configured with `options` (Configure).
std::unique_ptr<Reconstructor> MakeReconstructor(const std::string& name, const Json& options);

// Comma-separated registered names ("sphere,voxel"); throws fvg::UsageError for an unknown or no name.
std::vector<std::string> ParseMethodList(const std::string& comma_separated);

// Every option of the registered methods, once per name (an option several methods share, such
// as "threads", with the first one's help and default), with the methods that have it.
struct SharedMethodOption {
  MethodOption option;
  std::vector<std::string> methods;
};
std::vector<SharedMethodOption> RegisteredMethodOptions();
// Throws fvg::UsageError when `values` has a key that no registered method has (a misspelt option).
void CheckMethodOptionNames(const Json& values);

}  // namespace fvg
