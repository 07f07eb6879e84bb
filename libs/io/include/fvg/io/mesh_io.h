#pragma once
// Triangle meshes and point clouds, with IO for PLY, OBJ, OFF and STL through CGAL's readers
// and writers (kept in one .cpp: no CGAL header leaks from here).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fvg {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;  // counter-clockwise seen from outside

  bool empty() const { return faces.empty(); }
  Eigen::Vector3d BoundingMin() const;
  Eigen::Vector3d BoundingMax() const;
  // Signed volume by the divergence theorem (positive for outward-oriented closed meshes).
  double SignedVolume() const;
  double SurfaceArea() const;
  // Number of edges with other than exactly two incident faces (0 for a closed manifold mesh).
  std::size_t CountNonManifoldOrBoundaryEdges() const;
  bool IsClosed() const { return !faces.empty() && CountNonManifoldOrBoundaryEdges() == 0; }
  void Transform(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation);
};

// Reads PLY/OBJ/OFF/STL (polygons are fan-triangulated). Throws fvg::Error naming the file
// when it is missing, unreadable, of an unknown extension, or has no faces, NaN coordinates or
// out-of-range indices.
TriangleMesh ReadMesh(const std::filesystem::path& path);
// Writes by extension (.ply binary, .obj, .off, .stl), atomically.
void WriteMesh(const std::filesystem::path& path, const TriangleMesh& mesh);

// Points with optional normals and named per-point scalar properties (e.g. "grid_index",
// "state"), written to and read from PLY (binary little endian), atomically.
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;           // empty or one per point
  std::map<std::string, std::vector<int>> int_properties;       // one value per point
  std::map<std::string, std::vector<double>> double_properties; // one value per point

  std::size_t size() const { return points.size(); }
  bool HasNormals() const { return !normals.empty() && normals.size() == points.size(); }
};

void WritePointCloudPly(const std::filesystem::path& path, const PointCloud& cloud);
// Reads vertices (x, y, z), normals (nx, ny, nz) when present and every other vertex property
// (integer types into int_properties, float types into double_properties). Throws fvg::Error.
PointCloud ReadPointCloudPly(const std::filesystem::path& path);

// Polylines as a PLY with vertex and edge elements (e.g. finger trajectories), atomically.
void WritePolylinesPly(const std::filesystem::path& path,
                       const std::vector<std::vector<Eigen::Vector3d>>& polylines);

}  // namespace fvg
