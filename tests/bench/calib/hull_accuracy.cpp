// calib_hull_accuracy: what pose errors do to a visual hull, measured independently of the
// project's reconstruction stages (used by scripts/measure_pose_refinement.sh while fvg-eval
// and fvg-reconstruct are not available, and beside them when they are).
//
// Voxel carving with the dataset's masks and its cam_from_world poses on a grid around the
// ground-truth mesh (voxel centres projecting outside an image carve nothing there), then:
//   volume_ratio          hull volume / mesh volume (misplaced cones shrink the hull: < 1)
//   surface_to_mesh_*     distance of hull-surface voxels to the mesh surface (accuracy), m
//   mesh_to_surface_*     distance of mesh-surface samples (above the table) to the hull
//                         surface (completeness), m
//   mesh_outside_fraction share of mesh-surface samples carved away (the hull "tears")
// Usage: calib_hull_accuracy DATASET_DIR [--voxel-mm 1.0] [--json OUT.json]
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <opencv2/flann.hpp>
#include <random>
#include <string>
#include <vector>

#include "fvg/core/error.h"
#include "fvg/core/json.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/io/mesh_io.h"

namespace {

struct Stats {
  double mean = 0, median = 0, p95 = 0, max = 0;
};

Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  for (const double x : v) s.mean += x / v.size();
  s.median = v[v.size() / 2];
  s.p95 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.95 * v.size()))];
  s.max = v.back();
  return s;
}

fvg::Json ToJson(const Stats& s) {
  return fvg::Json{{"mean", s.mean}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

std::vector<Eigen::Vector3d> SampleSurface(const fvg::TriangleMesh& mesh, double spacing) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<Eigen::Vector3d> samples;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]], b = mesh.vertices[f[1]], c = mesh.vertices[f[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double expected = area / (spacing * spacing);
    int n = static_cast<int>(expected);
    if (u(rng) < expected - n) ++n;
    for (int k = 0; k < n; ++k) {
      double r1 = u(rng), r2 = u(rng);
      if (r1 + r2 > 1) {
        r1 = 1 - r1;
        r2 = 1 - r2;
      }
      samples.push_back(a + r1 * (b - a) + r2 * (c - a));
    }
  }
  return samples;
}

class NearestNeighbour {
 public:
  explicit NearestNeighbour(const std::vector<Eigen::Vector3d>& points) : data_(static_cast<int>(points.size()), 3, CV_32F) {
    for (std::size_t i = 0; i < points.size(); ++i)
      for (int k = 0; k < 3; ++k) data_.at<float>(static_cast<int>(i), k) = static_cast<float>(points[i][k]);
    index_ = std::make_unique<cv::flann::Index>(data_, cv::flann::KDTreeIndexParams(4));
  }
  std::vector<double> Distances(const std::vector<Eigen::Vector3d>& queries) const {
    std::vector<double> out;
    if (queries.empty()) return out;
    cv::Mat q(static_cast<int>(queries.size()), 3, CV_32F);
    for (std::size_t i = 0; i < queries.size(); ++i)
      for (int k = 0; k < 3; ++k) q.at<float>(static_cast<int>(i), k) = static_cast<float>(queries[i][k]);
    cv::Mat indices, dists;
    index_->knnSearch(q, indices, dists, 1, cv::flann::SearchParams(64));
    for (int i = 0; i < dists.rows; ++i) out.push_back(std::sqrt(static_cast<double>(dists.at<float>(i, 0))));
    return out;
  }

 private:
  cv::Mat data_;
  std::unique_ptr<cv::flann::Index> index_;
};

}  // namespace

int main(int argc, char** argv) {
  try {
    fvg::Require(argc >= 2, "usage: calib_hull_accuracy DATASET_DIR [--voxel-mm 1.0] [--json OUT.json]");
    std::string json_out;
    double voxel = 0.001;
    for (int i = 2; i + 1 < argc; i += 2) {
      const std::string key = argv[i];
      if (key == "--voxel-mm") voxel = std::stod(argv[i + 1]) * 1e-3;
      else if (key == "--json") json_out = argv[i + 1];
      else throw fvg::Error("unknown option " + key);
    }
    const fvg::Dataset dataset = fvg::ReadDataset(argv[1]);
    fvg::Require(!dataset.ground_truth_mesh.empty(), std::string(argv[1]) + ": no ground-truth mesh");
    const fvg::TriangleMesh mesh = fvg::ReadMesh(dataset.GroundTruthMeshPath());
    std::vector<cv::Mat> masks;
    std::vector<fvg::Camera> cameras;
    for (std::size_t i = 0; i < dataset.views.size(); ++i) {
      fvg::Require(dataset.HasMask(i), dataset.views[i].name + ": no mask");
      masks.push_back(fvg::ReadViewMask(dataset, i));
      cameras.push_back(dataset.views[i].GivenCamera());
    }

    const double margin = 0.02;
    Eigen::Vector3d lo = mesh.BoundingMin().array() - margin, hi = mesh.BoundingMax().array() + margin;
    lo.z() = std::max(lo.z(), 0.0);  // the table: nothing below z = 0
    const Eigen::Vector3i n = ((hi - lo) / voxel).array().ceil().cast<int>();
    const std::size_t total = static_cast<std::size_t>(n.x()) * n.y() * n.z();
    std::vector<unsigned char> inside(total, 1);
    auto index = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * n.y() + y) * n.x() + x; };
    auto centre = [&](int x, int y, int z) {
      return Eigen::Vector3d(lo.x() + (x + 0.5) * voxel, lo.y() + (y + 0.5) * voxel, lo.z() + (z + 0.5) * voxel);
    };
    for (std::size_t v = 0; v < cameras.size(); ++v) {
      const fvg::Camera& cam = cameras[v];
      const Eigen::Matrix<double, 3, 4> P = cam.ProjectionMatrix();
      for (int z = 0; z < n.z(); ++z)
        for (int y = 0; y < n.y(); ++y)
          for (int x = 0; x < n.x(); ++x) {
            const std::size_t id = index(x, y, z);
            if (!inside[id]) continue;
            const Eigen::Vector3d p = P * centre(x, y, z).homogeneous();
            if (p.z() <= 0) continue;
            Eigen::Vector2d pix = p.head<2>() / p.z();
            if (cam.intrinsics.HasDistortion()) pix = *cam.ProjectWorld(centre(x, y, z));
            const int u = static_cast<int>(std::lround(pix.x())), w = static_cast<int>(std::lround(pix.y()));
            if (u < 0 || w < 0 || u >= masks[v].cols || w >= masks[v].rows) continue;
            if (masks[v].at<unsigned char>(w, u) == 0) inside[id] = 0;
          }
    }
    std::size_t hull_voxels = 0;
    std::vector<Eigen::Vector3d> surface;
    for (int z = 0; z < n.z(); ++z)
      for (int y = 0; y < n.y(); ++y)
        for (int x = 0; x < n.x(); ++x) {
          if (!inside[index(x, y, z)]) continue;
          ++hull_voxels;
          bool border = false;
          const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
          for (const auto& o : d) {
            const int a = x + o[0], b = y + o[1], c = z + o[2];
            if (c < 0) continue;  // the table below is not a surface of the hull
            if (a < 0 || b < 0 || a >= n.x() || b >= n.y() || c >= n.z() || !inside[index(a, b, c)]) border = true;
          }
          if (border) surface.push_back(centre(x, y, z));
        }
    fvg::Require(!surface.empty(), std::string(argv[1]) + ": the hull is empty");

    const std::vector<Eigen::Vector3d> samples = SampleSurface(mesh, voxel / 2);
    const NearestNeighbour mesh_nn(samples), surface_nn(surface);
    const Stats accuracy = Summarise(mesh_nn.Distances(surface));
    // The mesh's bottom rests on the table, where the hull has no surface: leave it out.
    std::vector<Eigen::Vector3d> above_table;
    for (const Eigen::Vector3d& s : samples) {
      if (s.z() > lo.z() + 2 * voxel) above_table.push_back(s);
    }
    const Stats completeness = Summarise(surface_nn.Distances(above_table));
    std::size_t outside = 0;
    for (const Eigen::Vector3d& s : samples) {
      const Eigen::Vector3i c = ((s - lo) / voxel).array().floor().cast<int>();
      // A mesh sample is carved away when its voxel and all 6 neighbours are outside the hull.
      bool any = false;
      const int d[7][3] = {{0, 0, 0}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
      for (const auto& o : d) {
        const int a = c.x() + o[0], b = c.y() + o[1], e = c.z() + o[2];
        if (a < 0 || b < 0 || e < 0 || a >= n.x() || b >= n.y() || e >= n.z()) continue;
        any = any || inside[index(a, b, e)];
      }
      if (!any) ++outside;
    }
    const double mesh_volume = std::abs(mesh.SignedVolume());
    fvg::Json out{{"dataset", dataset.root.string()},
                  {"voxel_m", voxel},
                  {"views", cameras.size()},
                  {"hull_volume_m3", hull_voxels * voxel * voxel * voxel},
                  {"mesh_volume_m3", mesh_volume},
                  {"volume_ratio", hull_voxels * voxel * voxel * voxel / mesh_volume},
                  {"surface_to_mesh_m", ToJson(accuracy)},
                  {"mesh_to_surface_m", ToJson(completeness)},
                  {"chamfer_m", 0.5 * (accuracy.mean + completeness.mean)},
                  {"mesh_outside_fraction", static_cast<double>(outside) / samples.size()}};
    if (!json_out.empty()) fvg::WriteJsonFile(json_out, out);
    std::cout << out.dump() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "calib_hull_accuracy: error: " << e.what() << "\n";
    return 1;
  }
}
