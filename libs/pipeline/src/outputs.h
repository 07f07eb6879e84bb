#pragma once
// Internal: the files fvg-run writes (outputs, figures, report, summary).
#include <filesystem>
#include <vector>

#include "fvg/pipeline/pipeline.h"

namespace fvg {

// The fixed points of `surface` and, when the snapshot has normals, theirs (else `normals` is
// left empty).
void FixedSurfacePoints(const SurfaceSnapshot& surface, std::vector<Eigen::Vector3d>* points,
                        std::vector<Eigen::Vector3d>* normals);

// DIR/dataset.json whose masks are the silhouettes (DIR/masks/*.png) and whose images point to
// the input's; DIR/summary.json with each mask's centroid and area.
void WriteSilhouetteDataset(const Dataset& input, const std::vector<Silhouette>& silhouettes,
                            const std::filesystem::path& dir);

// surface.ply, grasp.json, trajectories.json + trajectories.ply + trajectory_<finger>.ply,
// centring.json.
void WriteRunOutputs(const PipelineResult& result, const PipelineOptions& options,
                     const std::filesystem::path& dir);
// figures/*.png; appends their relative paths to result->figures.
void WriteRunFigures(PipelineResult* result, const PipelineOptions& options, const std::filesystem::path& dir);
Json CompareRuns(const PlanningRun& a, const PlanningRun& b);
Json RunSummaryJson(const PipelineResult& result, const PipelineOptions& options);
// report.html; reads result.summary (RunSummaryJson's, filled before).
void WriteRunReport(const PipelineResult& result, const PipelineOptions& options, const std::filesystem::path& dir);

}  // namespace fvg
