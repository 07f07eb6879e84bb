#pragma once
// A 3D scene for the interactive view of report.html (fvg::HtmlReport::AddViewer3D): named
// layers of meshes, points, polylines, markers and arrows that the reader turns on and off,
// rotates and zooms (three.js from Debian's libjs-three, inlined in the report; see docs/reports.md).
//
// Geometry is stored compactly for inlining: positions quantised to 16 bits per coordinate over
// each layer's bounding box (an error below 1/131070 of the box, 1.5 µm on a 20 cm object),
// indices as 16- or 32-bit integers, colours as bytes, all base64. Meshes above a face budget are
// decimated by vertex clustering and point sets above a point budget are subsampled, so a report
// stays a few MB whatever the inputs (DecimateForDisplay; the full-resolution data are the PLY
// files beside the report).
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "fvg/core/json.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

struct Scene3DBudget {
  std::size_t max_mesh_faces = 20000;  // per mesh layer
  std::size_t max_points = 50000;      // per point layer
};

struct LayerStyle {
  cv::Scalar color{150, 150, 150};  // BGR, as the figures' colours
  double opacity = 1.0;
  bool visible = true;  // shown when the view opens
  bool flat = false;    // meshes: flat shading (facets of a polyhedral hull)
};

class Scene3D {
 public:
  explicit Scene3D(std::string name = "", Scene3DBudget budget = {});

  const std::string& name() const { return name_; }
  std::size_t layer_count() const { return layers_.size(); }

  // `vertex_colors` (BGR, empty or one per vertex) colour the mesh instead of style.color.
  void AddMesh(const std::string& layer, const TriangleMesh& mesh, const LayerStyle& style = {},
               const std::vector<cv::Scalar>& vertex_colors = {});
  // Points drawn as squares of `size_m` metres (perspective-scaled).
  void AddPoints(const std::string& layer, const std::vector<Eigen::Vector3d>& points, double size_m,
                 const LayerStyle& style = {}, const std::vector<cv::Scalar>& point_colors = {});
  void AddPolylines(const std::string& layer, const std::vector<std::vector<Eigen::Vector3d>>& polylines,
                    const LayerStyle& style = {}, bool closed = false);
  void AddSegments(const std::string& layer,
                   const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& segments,
                   const LayerStyle& style = {});
  // Spheres of `radius_m`, each with an optional text label (empty or one per marker).
  void AddMarkers(const std::string& layer, const std::vector<Eigen::Vector3d>& centers, double radius_m,
                  const LayerStyle& style = {}, const std::vector<std::string>& labels = {});
  // Arrows from each origin along its direction, `length_m` long.
  void AddArrows(const std::string& layer, const std::vector<Eigen::Vector3d>& origins,
                 const std::vector<Eigen::Vector3d>& directions, double length_m, const LayerStyle& style = {});
  // A colour bar under the view for per-vertex colours made with colors::Ramp((v - min) /
  // (max - min)).
  void SetColorBar(const std::string& title, double min, double max, const std::string& unit);

  // {"name", "layers": [...], "colorbar"?}; every layer has "name", "kind" and its data.
  Json ToJson() const;

 private:
  std::string name_;
  Scene3DBudget budget_;
  std::vector<Json> layers_;
  Json colorbar_;
};

// A mesh with at most `max_faces` faces for display: vertex clustering on a uniform grid whose
// cell is enlarged until the face count fits (cluster position and colour: the mean of its
// vertices; faces that collapse or repeat are dropped). Works on any triangle soup, including
// non-manifold results of other tools. Returns the mesh unchanged when it already fits.
// `colors` (optional, one per vertex) are carried to `out_colors`.
TriangleMesh DecimateForDisplay(const TriangleMesh& mesh, std::size_t max_faces,
                                const std::vector<cv::Scalar>* colors = nullptr,
                                std::vector<cv::Scalar>* out_colors = nullptr);

}  // namespace fvg
