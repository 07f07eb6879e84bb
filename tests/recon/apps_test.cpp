// End-to-end through the apps: an analytic-sphere dataset written with fvg_io, then
// fvg-silhouettes (thresholding the images) and fvg-reconstruct; outputs checked against the
// analytic sphere. Skips when the app binaries are not built.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "analytic_scene.h"
#include "fvg/core/json.h"
#include "fvg/io/dataset.h"
#include "fvg/io/image_io.h"
#include "fvg/recon/surface_io.h"
#include "fvg_test.h"

namespace fvg {
namespace {

namespace fs = std::filesystem;

int RunCommand(const std::string& command) { return std::system((command + " > /dev/null 2>&1").c_str()); }

TEST(Apps, SilhouettesThenReconstructOnAnAnalyticSphere) {
  const fs::path sil_app = testing::BinDir() / "fvg-silhouettes";
  const fs::path rec_app = testing::BinDir() / "fvg-reconstruct";
  if (!fs::exists(sil_app) || !fs::exists(rec_app)) GTEST_SKIP() << "apps not built in " << testing::BinDir();
  testing::TempDir tmp;
  const Eigen::Vector3d S(0.0, 0.0, 0.05);
  const double R = 0.05;
  const auto sphere = testing::MakeSphere(S, R);
  const auto cams = testing::PaperStations(S, 0.5, 240, 180, 300);
  Dataset d;
  d.root = tmp.path() / "input";
  fs::create_directories(d.root / "images");
  for (std::size_t i = 0; i < cams.size(); ++i) {
    DatasetView v;
    v.name = "view_" + std::to_string(i);
    v.image = "images/" + v.name + ".png";
    v.camera = cams[i].intrinsics;
    v.cam_from_world = cams[i].cam_from_world;
    // A bright sphere on a dark background (grey 200 on 30).
    cv::Mat image = testing::RasteriseMask(cams[i], sphere.AsHit());
    image = image / 255 * 170 + 30;
    WriteImageAtomic(d.root / v.image, image);
    d.views.push_back(v);
  }
  WriteDatasetJson(d);
  const fs::path sil = tmp.path() / "sil", out = tmp.path() / "out";
  ASSERT_EQ(RunCommand(sil_app.string() + " -q --dataset " + d.root.string() + " --out " + sil.string()), 0);
  const Json sil_summary = ReadJsonFile(sil / "summary.json");
  ASSERT_EQ(sil_summary["views"].size(), cams.size());
  for (std::size_t i = 0; i < cams.size(); ++i) {
    // The centroid of a sphere's image is close to the projection of its centre.
    const Eigen::Vector2d c(sil_summary["views"][i]["centroid"][0], sil_summary["views"][i]["centroid"][1]);
    EXPECT_LT((c - *cams[i].ProjectWorld(S)).norm(), 1.0) << i;
  }
  EXPECT_TRUE(ReadDataset(sil).AllViewsHaveMasks());

  ASSERT_EQ(RunCommand(rec_app.string() + " -q --dataset " + sil.string() + " --method sphere --ns 600 --out " +
                       out.string()),
            0);
  const Json summary = ReadJsonFile(out / "summary.json");
  EXPECT_EQ(summary["method"], "sphere");
  EXPECT_EQ(summary["points_lost"], 0);
  EXPECT_EQ(summary["points_fixed"], 600);  // N = 10
  EXPECT_GT(summary["iterations"].get<int>(), 0);
  EXPECT_GE(summary["time_ms"].get<double>(), 0.0);
  // The latency, masks in memory -> surface: the set-up and the compression, no file work.
  EXPECT_DOUBLE_EQ(summary["latency_ms"].get<double>(),
                   summary["latency"]["setup_ms"].get<double>() + summary["latency"]["reconstruction_ms"].get<double>());
  EXPECT_LT(summary["latency_ms"].get<double>(), summary["total_time_ms"].get<double>());
  const auto surface = ReadSurfacePly(out / "surface.ply");
  ASSERT_EQ(surface->topology->grid_resolution, 10);
  for (std::size_t i = 0; i < surface->positions.size(); ++i) {
    ASSERT_EQ(surface->states[i], PointState::kFixed);
    // On or just outside the sphere (the hull of 13 views contains it; 1 px = 1.7 mm here).
    const double r = (surface->positions[i] - S).norm();
    EXPECT_GT(r, R - 0.002);
    EXPECT_LT(r, R * 1.25);
    EXPECT_GT(surface->normals[i].dot((surface->positions[i] - S).normalized()), 0.7);
  }
  // The same points as a closed mesh beside it, holding the sphere (volume within the hull's
  // bulge: between the sphere's and 1.25^3 times it).
  const TriangleMesh mesh = ReadMesh(out / "surface_mesh.ply");
  EXPECT_TRUE(mesh.IsClosed());
  EXPECT_EQ(mesh.vertices.size(), 600u);
  EXPECT_TRUE(summary["surface_mesh"]["closed"].get<bool>());
  EXPECT_EQ(summary["surface_mesh"]["holes"], 0);
  const double sphere_volume = 4.0 / 3.0 * M_PI * R * R * R;
  EXPECT_GT(mesh.SignedVolume(), 0.9 * sphere_volume);
  EXPECT_LT(mesh.SignedVolume(), 1.25 * 1.25 * 1.25 * sphere_volume);
  // Bad input: a dataset without masks is a clear error, non-zero exit.
  EXPECT_NE(RunCommand(rec_app.string() + " -q --dataset " + d.root.string() + " --out " + (tmp.path() / "x").string()),
            0);
  EXPECT_NE(RunCommand(rec_app.string() + " -q --dataset " + sil.string() + " --method nope --out " +
                       (tmp.path() / "y").string()),
            0);
}

}  // namespace
}  // namespace fvg
