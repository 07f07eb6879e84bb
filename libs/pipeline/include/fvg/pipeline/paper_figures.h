#pragma once
// The paper's figures, drawn with fvg_figures' software projection (PNG, legible at 960 x 720):
//   Fig. 2  the camera stations around the object (with the rings the camera travels),
//   Fig. 4  intermediate steps of the sphere compression seen from one view,
//   Figs. 7/8 the final surface with the grasp, the sequence of grasp points and the finger
//           trajectories,
// plus the quality indices over the iterations, the centring loop and the stage times.
#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fvg/core/camera.h"
#include "fvg/core/surface.h"
#include "fvg/grasp/planner.h"
#include "fvg/pipeline/centering.h"

namespace fvg {

struct SceneExtent {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.1;
};

// Stations: the object's points (e.g. the final surface or mesh vertices; may be empty), every
// camera as a frustum labelled with its index, the optical axes toward `center`, the circles
// through the camera centres of each ring (cameras grouped by height) and the table grid.
void WriteStationsFigure(const std::filesystem::path& path, const std::vector<Camera>& cameras,
                         const Eigen::Vector3d& center, const std::vector<Eigen::Vector3d>& object_points,
                         const std::vector<Eigen::Vector3d>& object_normals, const std::string& title,
                         int width, int height);

// One snapshot drawn from `view`: fixed points shaded by their normals, moving points grey,
// points that entered once orange, lost points red (left out when `show_lost` is false).
cv::Mat RenderSnapshot(const SurfaceSnapshot& snapshot, const Camera& view, const std::string& title,
                       bool show_lost = false);
// Up to `panels` snapshots evenly spread over the sequence (first and last included), tiled.
void WriteReconstructionStepsFigure(const std::filesystem::path& path,
                                    const std::vector<std::shared_ptr<const SurfaceSnapshot>>& snapshots,
                                    const Camera& view, int panels, const std::string& title);

// Final surface, contacts (labelled by finger), their normals, the outer triangle, the
// sequence of target contacts (blue) and the finger trajectories (green).
void WriteGraspFigure(const std::filesystem::path& path, const SurfaceSnapshot& surface,
                      const PlannerResult& planner, const std::vector<std::vector<Eigen::Vector3d>>& finger_paths,
                      const Camera& view, const std::string& title);

// CEI and EEGI (degrees, with the thresholds) and the prism area over the target sequence.
void WriteIndicesFigure(const std::filesystem::path& path, const PlannerResult& planner,
                        double max_cei_deg, double max_eegi_deg);

// Centring: image error (px) per iteration and the camera's path seen from above.
void WriteCentringFigure(const std::filesystem::path& path, const CenteringResult& centering);

// Bar chart of stage wall times (ms).
void WriteStageTimesFigure(const std::filesystem::path& path, const std::vector<std::string>& stages,
                           const std::vector<double>& ms, const std::string& title);

// The extent used for the orbit views: a sphere holding the snapshot's non-lost points.
SceneExtent ExtentOf(const SurfaceSnapshot& snapshot);

}  // namespace fvg
