#pragma once
// Analytic inputs of the evaluation tests: an icosphere and the evaluation inputs of a sphere.
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "../hull/synthetic_views.h"
#include "fvg/eval/evaluation.h"
#include "fvg/io/mesh_io.h"

namespace fvg {

// Icosphere (independent construction): subdivided icosahedron pushed onto the sphere.
inline TriangleMesh Icosphere(double radius, int levels, const Eigen::Vector3d& c = Eigen::Vector3d::Zero()) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v{{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int, 3>> f{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                    {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                    {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto m = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      mid[key] = static_cast<int>(v.size()) - 1;
      return static_cast<int>(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> g;
    for (const auto& tri : f) {
      const int a = m(tri[0], tri[1]), b = m(tri[1], tri[2]), cc = m(tri[2], tri[0]);
      g.push_back({tri[0], a, cc});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], cc, b});
      g.push_back({a, b, cc});
    }
    f = g;
  }
  TriangleMesh mesh;
  for (const auto& p : v) mesh.vertices.push_back(c + radius * p);
  mesh.faces = f;
  return mesh;
}

// The evaluation inputs of an analytic sphere (radius `radius` around `c`) seen by `cameras` with
// exact masks, the bounding sphere of radius 0.08 around it; with `with_truth` its level-4
// icosphere (0.2 mm facets) as the ground truth.
inline EvalInputs SphereEvalInputs(const std::string& name, std::vector<Camera> cameras, const Eigen::Vector3d& c,
                            double radius, bool with_truth) {
  EvalInputs in;
  in.name = name;
  in.cameras = std::move(cameras);
  for (const auto& cam : in.cameras) in.masks.push_back(testing::SphereMask(cam, c, radius));
  in.center = c;
  in.radius = 0.08;
  if (with_truth) {
    in.has_truth = true;
    in.truth = Icosphere(radius, 4, c);
  }
  return in;
}

}  // namespace fvg
