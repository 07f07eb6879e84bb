#pragma once
// A synthetic scene: one object mesh on a table (plane z = 0), a background, a light, and an
// optional procedural texture on the object (so that ORB/SIFT features exist on it).
#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "fvg/io/mesh_io.h"

namespace fvg {

enum class TextureKind {
  kNone,     // uniform albedo
  kChecker,  // 3D checkerboard of `cell_size` in object (world) coordinates
  kNoise,    // 3D solid value noise (a few octaves), high contrast blobs: good for features
  kMixed,    // noise modulated by the checker
};
// "none", "checker", "noise", "mixed"; throws fvg::Error for anything else.
TextureKind ParseTextureKind(const std::string& name);
std::string TextureKindName(TextureKind kind);

struct ProceduralTexture {
  TextureKind kind = TextureKind::kNone;
  double cell_size = 0.01;  // m: checker cell / noise feature size
  double contrast = 0.45;   // albedo is multiplied by a factor in [1 - contrast, 1]
  std::uint64_t seed = 7;   // noise lattice seed
  // Multiplicative albedo factor in [1 - contrast, 1] at a point (object coordinates).
  double Factor(const Eigen::Vector3d& point) const;
};

struct Scene {
  TriangleMesh object;                       // world coordinates (resting on z = 0)
  // Colours are linear RGB in [0, 1]; images are written BGR8.
  Eigen::Vector3d object_rgb{0.85, 0.85, 0.9};
  ProceduralTexture texture;
  bool show_table = true;
  double table_half_extent = 1.0;            // table is the square |x|, |y| <= this at z = 0
  Eigen::Vector3d table_rgb{0.10, 0.10, 0.11};
  ProceduralTexture table_texture;           // optional (features for pose refinement)
  Eigen::Vector3d background_rgb{0.02, 0.02, 0.03};
  Eigen::Vector3d light_direction{0.3, -0.4, 1.0};  // world direction toward the light
  double ambient = 0.45;                     // shade = ambient + (1 - ambient) * max(0, n.l)
  bool shadows = false;                      // cast shadows of the object (on the table, itself)
  // Corner normals are averaged over neighbouring faces within this angle (smooth shading that
  // keeps creases such as a cylinder's rim sharp).
  double crease_angle_deg = 40.0;

  bool Check(std::string* why = nullptr) const;
};

}  // namespace fvg
