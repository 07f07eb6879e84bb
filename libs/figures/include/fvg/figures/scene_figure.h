#pragma once
// Software rendering of 3D points, shaded triangles, markers, polylines and camera frusta through a
// fvg::Camera into a PNG and an SVG (fvg::Figure): enough for the paper's figures (stations around
// the object, steps of the reconstruction, the final surface with the grasp and the finger
// trajectories) and pictures of reconstructed meshes.
//
// Primitives are collected first and drawn from far to near (painter's algorithm on each
// primitive's mean depth), so nearer points cover farther ones. Segments are clipped at the
// camera's near plane. A title, a legend of the named primitives and, optionally, world axes are
// overlaid in image space.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fvg/core/camera.h"
#include "fvg/figures/figure.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

// Colours (BGR) that read well on white and in greyscale print.
namespace colors {
inline const cv::Scalar kBlack{0, 0, 0};
inline const cv::Scalar kGrey{150, 150, 150};
inline const cv::Scalar kLightGrey{215, 215, 215};
inline const cv::Scalar kWhite{255, 255, 255};
inline const cv::Scalar kBlue{180, 90, 30};
inline const cv::Scalar kOrange{14, 127, 255};
inline const cv::Scalar kGreen{44, 160, 44};
inline const cv::Scalar kRed{40, 39, 214};
inline const cv::Scalar kPurple{189, 103, 148};
inline const cv::Scalar kBrown{75, 86, 140};
inline const cv::Scalar kPink{194, 119, 227};
inline const cv::Scalar kOlive{34, 189, 188};
inline const cv::Scalar kCyan{207, 190, 23};
// The i-th colour of a qualitative palette (cycles).
cv::Scalar Palette(std::size_t i);
// Maps t in [0, 1] to a blue→yellow colour ramp (viridis-like), e.g. for depth or a scalar.
cv::Scalar Ramp(double t);
}  // namespace colors

// A camera for figures: looks at `target` from the direction given by azimuth (about +z, from
// +x) and elevation (above the xy plane), far enough that a sphere of `radius` around the
// target fills about 80% of the shorter image side with the given vertical field of view.
Camera OrbitCamera(const Eigen::Vector3d& target, double radius, double azimuth_deg,
                   double elevation_deg, int width, int height, double vertical_fov_deg = 35.0);

class SceneFigure : public Figure {
 public:
  explicit SceneFigure(const Camera& view, const cv::Scalar& background = colors::kWhite);

  const Camera& view() const { return view_; }

  // Pixel of a world point (x right, y down, (0,0) = centre of the top-left pixel), or nullopt
  // when it is behind the near plane.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& point_world) const;

  // Every Add* with a non-empty `legend` adds one legend entry (once per distinct label).
  void AddPoints(const std::vector<Eigen::Vector3d>& points, const cv::Scalar& color,
                 int radius_px = 1, const std::string& legend = "");
  // One colour per point (sizes must match).
  void AddColoredPoints(const std::vector<Eigen::Vector3d>& points,
                        const std::vector<cv::Scalar>& point_colors, int radius_px = 1,
                        const std::string& legend = "", const cv::Scalar& legend_color = colors::kGrey);
  // Points shaded by a simple headlight term |n · view direction| (normals may be empty: then
  // shaded by depth), which reads as a surface rather than a cloud.
  void AddShadedPoints(const std::vector<Eigen::Vector3d>& points,
                       const std::vector<Eigen::Vector3d>& normals, const cv::Scalar& color,
                       int radius_px = 1, const std::string& legend = "");
  // The triangles of a mesh, each filled with `color` shaded by |face normal · view direction|
  // (triangles reaching behind the camera are left out).
  void AddShadedMesh(const TriangleMesh& mesh, const cv::Scalar& color, const std::string& legend = "");
  void AddPolyline(const std::vector<Eigen::Vector3d>& points, const cv::Scalar& color,
                   int thickness_px = 1, const std::string& legend = "", bool closed = false);
  void AddSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const cv::Scalar& color,
                  int thickness_px = 1);
  // A filled disc with a dark outline (contacts, centres), with an optional text label beside it.
  void AddMarker(const Eigen::Vector3d& point, const cv::Scalar& color, int radius_px = 5,
                 const std::string& label = "", const std::string& legend = "");
  // A short arrow from `origin` along `direction` (length in world units).
  void AddArrow(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double length,
                const cv::Scalar& color, int thickness_px = 2, const std::string& legend = "");
  void AddText(const Eigen::Vector3d& anchor, const std::string& text,
               const cv::Scalar& color = colors::kBlack);
  // x (red), y (green), z (blue) axes of the world frame at `origin`, labelled.
  void AddWorldAxes(const Eigen::Vector3d& origin, double length);
  // A camera drawn as a pyramid (centre to the image corners at `depth` in front of it), its
  // optical axis dashed out to `axis_length` (0: none), and an optional label.
  void AddCameraFrustum(const Camera& camera, double depth, const cv::Scalar& color,
                        const std::string& label = "", double axis_length = 0.0,
                        const std::string& legend = "");
  // A square grid in the plane z = `height` (the table), centred at `center`.
  void AddGroundGrid(const Eigen::Vector3d& center, double half_size, int cells,
                     const cv::Scalar& color = colors::kLightGrey);

  void SetTitle(const std::string& title) { title_ = title; }
  // A line of small text at the bottom left (e.g. parameters of the run).
  void SetFootnote(const std::string& footnote) { footnote_ = footnote; }
  void SetShowLegend(bool show) { show_legend_ = show; }

  void Draw(figures_detail::Canvas& canvas) const override;
  cv::Size DefaultSize() const override { return {view_.intrinsics.width, view_.intrinsics.height}; }

  // Draws everything into a new BGR image of the view camera's size.
  cv::Mat Render() const { return RenderImage(); }
  // PNG at `path` and SVG beside it (SaveAll), atomically.
  void Save(const std::filesystem::path& path) const { SaveAll(path); }

  std::size_t primitive_count() const { return primitives_.size(); }

 private:
  enum class Kind { kPoint, kSegment, kMarker, kText, kTriangle };
  struct Primitive {
    Kind kind;
    double depth;
    Eigen::Vector2d a, b;  // pixels
    cv::Scalar color;
    int size;  // radius or thickness
    std::string text;
    bool dashed = false;
    Eigen::Vector2d c = Eigen::Vector2d::Zero();  // third corner (triangles)
  };
  struct LegendEntry {
    std::string label;
    cv::Scalar color;
    bool line;
  };

  void AddLegend(const std::string& label, const cv::Scalar& color, bool line);
  void PushSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const cv::Scalar& color,
                   int thickness, bool dashed = false);

  Camera view_;
  cv::Scalar background_;
  double near_ = 1e-4;
  std::vector<Primitive> primitives_;
  std::vector<LegendEntry> legend_;
  std::string title_, footnote_;
  bool show_legend_ = true;
};

// Lays out equally sized images in a grid (`columns` per row) with a caption under each and an
// optional title above; images of another size are resized to the first one's. (Raster only: for
// PNG + SVG use a FigureGrid of ImageFigures or SceneFigures.)
cv::Mat TileImages(const std::vector<cv::Mat>& images, const std::vector<std::string>& captions,
                   int columns, const std::string& title = "");

}  // namespace fvg
