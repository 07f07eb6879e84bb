#pragma once
// Object library for synthetic scenes: analytic shapes as closed triangle meshes of chosen
// resolution, plus any mesh file, placed resting on the table (plane z = 0, metres).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "fvg/io/mesh_io.h"

namespace fvg {

// How a built-in shape is tessellated and where an object is put on the table.
struct ObjectOptions {
  // Tessellation: number of segments around the vertical axis of built-in shapes (the other
  // directions get a proportional count). 128 gives a 16k-triangle sphere. Ignored for files.
  int resolution = 96;
  // Uniform scale applied to built-in default sizes and to mesh files (about the object's
  // own origin, before placement).
  double scale = 1.0;
  // Placement: rotate about the vertical axis by `yaw_deg`, then shift so that the lowest point
  // is at z = 0 and the centre of the xy bounding box is at `offset_xy`.
  double yaw_deg = 0.0;
  Eigen::Vector2d offset_xy = Eigen::Vector2d::Zero();
  // For mesh files: when false, keep the file's x/y (only yaw, scale and the z drop are applied,
  // and offset_xy is added to the file's x/y instead of replacing the centre).
  bool center_mesh_file_xy = true;

  bool Check(std::string* why = nullptr) const;
};

// Names accepted by MakeObject besides mesh paths:
// "sphere", "ellipsoid", "cylinder", "smooth-prism", "bottle", "torus", "cube".
std::vector<std::string> BuiltinObjectNames();
bool IsBuiltinObject(const std::string& name);

// Built-in default sizes (scale = 1), all about 10-20 cm like the paper's objects:
//   sphere        radius 0.05
//   ellipsoid     semi-axes (0.06, 0.04, 0.05)
//   cylinder      radius 0.04, height 0.12
//   smooth-prism  square 0.08 x 0.08 (half side 0.04), vertical edges rounded with radius 0.015,
//                 height 0.12 (the paper's Fig. 8)
//   bottle        solid of revolution: body radius 0.035 (height 0.11), shoulder, neck radius
//                 0.013, total height 0.20
//   torus         major radius 0.05, minor radius 0.02, axis vertical (hole seen from the top)
//   cube          side 0.08
// Throws fvg::Error for an unknown name that is not a readable mesh file (ReadMesh's message).
TriangleMesh MakeObject(const std::string& name_or_mesh_path, const ObjectOptions& options = {});

// Applies ObjectOptions placement (scale, yaw, rest on z = 0, xy offset) to any mesh.
void PlaceOnTable(TriangleMesh* mesh, const ObjectOptions& options, bool center_xy = true);

// ---- Primitives (closed, outward-oriented, centred on the origin unless stated) ----
// UV sphere: `segments` around, segments/2 rings; the vertices lie on the sphere.
TriangleMesh MakeSphereMesh(double radius, int segments);
TriangleMesh MakeEllipsoidMesh(const Eigen::Vector3d& semi_axes, int segments);
// Cylinder with axis z from z = 0 to z = height, caps included.
TriangleMesh MakeCylinderMesh(double radius, double height, int segments);
// Square prism (axis z, from 0 to height) with the four vertical edges rounded;
// `segments_per_corner` segments on each quarter circle.
TriangleMesh MakeSmoothPrismMesh(double half_side, double corner_radius, double height,
                                 int segments_per_corner);
// Box [-size/2, size/2] in x, y and [0, size.z] in z.
TriangleMesh MakeBoxMesh(const Eigen::Vector3d& size);
// Solid of revolution about z of the profile (radius, z) listed from bottom to top; the first
// and last points may have radius 0 (closed by a pole) or not (closed by a flat cap).
TriangleMesh MakeRevolutionMesh(const std::vector<Eigen::Vector2d>& profile_radius_z,
                                int segments);
// Bottle profile scaled to `height` (see MakeObject), revolved with `segments`.
TriangleMesh MakeBottleMesh(double height, int segments);
// Torus with vertical axis, centred at the origin (z from -minor to +minor).
TriangleMesh MakeTorusMesh(double major_radius, double minor_radius, int major_segments,
                           int minor_segments);

}  // namespace fvg
