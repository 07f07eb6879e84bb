#include "fvg/sim/scene.h"

#include <algorithm>
#include <cmath>

#include "fvg/core/error.h"

namespace fvg {
namespace {

// Integer lattice hash (splitmix64 finaliser) to [0, 1).
double LatticeValue(std::int64_t i, std::int64_t j, std::int64_t k, std::uint64_t seed) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(i) * 0xBF58476D1CE4E5B9ull;
  h ^= static_cast<std::uint64_t>(j) * 0x94D049BB133111EBull;
  h ^= static_cast<std::uint64_t>(k) * 0xD6E8FEB86659FD93ull;
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

double Smooth(double t) { return t * t * (3.0 - 2.0 * t); }

// Trilinear value noise with smooth interpolation, in [0, 1].
double ValueNoise(const Eigen::Vector3d& p, std::uint64_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const auto i = static_cast<std::int64_t>(fx), j = static_cast<std::int64_t>(fy),
             k = static_cast<std::int64_t>(fz);
  const double tx = Smooth(p.x() - fx), ty = Smooth(p.y() - fy), tz = Smooth(p.z() - fz);
  double c[2][2][2];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int d = 0; d < 2; ++d) c[a][b][d] = LatticeValue(i + a, j + b, k + d, seed);
  auto lerp = [](double x, double y, double t) { return x + (y - x) * t; };
  const double x00 = lerp(c[0][0][0], c[1][0][0], tx), x10 = lerp(c[0][1][0], c[1][1][0], tx);
  const double x01 = lerp(c[0][0][1], c[1][0][1], tx), x11 = lerp(c[0][1][1], c[1][1][1], tx);
  return lerp(lerp(x00, x10, ty), lerp(x01, x11, ty), tz);
}

double Checker(const Eigen::Vector3d& q) {
  const auto parity = static_cast<std::int64_t>(std::floor(q.x())) +
                      static_cast<std::int64_t>(std::floor(q.y())) +
                      static_cast<std::int64_t>(std::floor(q.z()));
  return (parity & 1) ? 1.0 : 0.0;
}

}  // namespace

TextureKind ParseTextureKind(const std::string& name) {
  if (name == "none") return TextureKind::kNone;
  if (name == "checker") return TextureKind::kChecker;
  if (name == "noise") return TextureKind::kNoise;
  if (name == "mixed") return TextureKind::kMixed;
  throw Error("unknown texture '" + name + "' (expected none, checker, noise or mixed)");
}

std::string TextureKindName(TextureKind kind) {
  switch (kind) {
    case TextureKind::kNone: return "none";
    case TextureKind::kChecker: return "checker";
    case TextureKind::kNoise: return "noise";
    case TextureKind::kMixed: return "mixed";
  }
  return "none";
}

double ProceduralTexture::Factor(const Eigen::Vector3d& point) const {
  if (kind == TextureKind::kNone) return 1.0;
  const Eigen::Vector3d q = point / cell_size;
  double value = 1.0;
  if (kind == TextureKind::kChecker) {
    value = Checker(q);
  } else {
    // Two octaves, then a steep contrast curve: blobs with sharp edges give corners and blobs
    // for ORB/SIFT at several scales.
    const double n = (2.0 * ValueNoise(q, seed) + ValueNoise(2.03 * q, seed + 1)) / 3.0;
    value = Smooth(std::clamp((n - 0.38) / 0.24, 0.0, 1.0));
    if (kind == TextureKind::kMixed) value = 0.5 * (value + Checker(0.5 * q));
  }
  return 1.0 - contrast * (1.0 - value);
}

bool Scene::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (object.empty()) return fail("the scene has no object triangles");
  for (const auto& v : object.vertices)
    if (!v.allFinite()) return fail("object vertex is not finite");
  const int n = static_cast<int>(object.vertices.size());
  for (const auto& f : object.faces)
    for (int i : f)
      if (i < 0 || i >= n) return fail("object face index out of range");
  auto colour_ok = [](const Eigen::Vector3d& c) {
    return c.allFinite() && (c.array() >= 0).all() && (c.array() <= 1).all();
  };
  if (!colour_ok(object_rgb) || !colour_ok(table_rgb) || !colour_ok(background_rgb))
    return fail("colours must be in [0, 1]");
  if (!(light_direction.allFinite() && light_direction.norm() > 0))
    return fail("light direction must be a non-zero vector");
  if (!(ambient >= 0 && ambient <= 1)) return fail("ambient must be in [0, 1]");
  if (!(table_half_extent > 0)) return fail("table half extent must be positive");
  for (const auto* t : {&texture, &table_texture}) {
    if (!(t->cell_size > 0)) return fail("texture cell size must be positive");
    if (!(t->contrast >= 0 && t->contrast <= 1)) return fail("texture contrast must be in [0, 1]");
  }
  return true;
}

}  // namespace fvg
