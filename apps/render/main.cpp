// fvg-render: renders a synthetic dataset (object on a table, paper camera stations) with exact
// ground truth: images/, masks/, object.ply, dataset.json (given and true poses), summary.json.
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "fvg/app/app.h"
#include "fvg/core/error.h"
#include "fvg/core/progress.h"
#include "fvg/sim/objects.h"
#include "fvg/sim/render_dataset.h"
#include "fvg/sim/renderer.h"
#include "fvg/sim/stations.h"

int main(int argc, char** argv) {
  // Flags bind to the options structs (their defaults are the flags' defaults); the values an
  // option struct holds in other units or forms are converted from its default.
  std::string object;
  std::filesystem::path out;
  fvg::RenderDatasetOptions options;
  fvg::Scene scene;
  int width = options.intrinsics.width, height = options.intrinsics.height;
  double fx = options.intrinsics.fx, fy = 0.0;  // fy 0: = fx
  std::vector<double> distortion;
  fvg::StationOptions stations;
  std::string layout = "paper";
  int sphere_views = 13;
  std::vector<double> center;
  std::string texture = fvg::TextureKindName(scene.texture.kind),
              table_texture = fvg::TextureKindName(scene.table_texture.kind);
  double pose_error_mm = options.pose_error.translation_m * 1e3,
         hand_eye_mm = options.pose_error.hand_eye_translation_m * 1e3;
  fvg::ObjectOptions object_options;
  std::vector<double> offset;
  bool no_top = !stations.include_top;

  auto configure = [&](CLI::App& app) {
    app.add_option("--object", object,
                   "Built-in shape (sphere, ellipsoid, cylinder, smooth-prism, bottle, torus, cube) "
                   "or a mesh file (PLY/OBJ/OFF/STL, metres)")->required();
    app.add_option("--out", out, "Output dataset folder")->required();
    app.add_option("--width", width, "Image width (pixels)")->capture_default_str();
    app.add_option("--height", height, "Image height (pixels)")->capture_default_str();
    app.add_option("--fx", fx, "Focal length (pixels)")->capture_default_str();
    app.add_option("--fy", fy, "Focal length y (pixels; default = fx)");
    app.add_option("--distortion", distortion, "OpenCV distortion k1 k2 p1 p2 [k3 [k4 k5 k6]]")
        ->delimiter(',');
    app.add_option("--layout", layout, "Camera layout: paper (top + two rings) or sphere")
        ->check(CLI::IsMember({"paper", "sphere"}))->capture_default_str();
    app.add_option("--views", sphere_views, "Number of views of the sphere layout")
        ->check(fvg::WithinLimit(1, fvg::limits::kViews))->capture_default_str();
    app.add_option("--n1", stations.n1, "Views on ring 1")->capture_default_str();
    app.add_option("--n2", stations.n2, "Views on ring 2")->capture_default_str();
    app.add_option("--alpha1", stations.alpha1_deg, "Ring 1 angle to the vertical (deg)")->capture_default_str();
    app.add_option("--alpha2", stations.alpha2_deg, "Ring 2 angle to the vertical (deg)")->capture_default_str();
    app.add_option("--r1", stations.r1, "Ring 1 radius (m; default distance*sin(alpha1))");
    app.add_option("--r2", stations.r2, "Ring 2 radius (m; default distance*sin(alpha2))");
    app.add_option("--distance", stations.distance, "Camera-to-centre distance (m)")->capture_default_str();
    app.add_option("--top-distance", stations.top_distance, "Height of the top view above the centre (m)")
        ->capture_default_str();
    app.add_flag("--no-top", no_top, "Leave out the top view");
    app.add_option("--center", center, "Point the stations look at: x,y,z (m; default: centre of the object's bounding box)")
        ->delimiter(',')->expected(3);
    app.add_option("--texture", texture, "Object texture: none, checker, noise, mixed")
        ->check(CLI::IsMember({"none", "checker", "noise", "mixed"}))->capture_default_str();
    app.add_option("--texture-cell", scene.texture.cell_size, "Texture feature size (m)")->capture_default_str();
    app.add_option("--table-texture", table_texture, "Table texture: none, checker, noise, mixed")
        ->check(CLI::IsMember({"none", "checker", "noise", "mixed"}))->capture_default_str();
    app.add_option("--table-extent", scene.table_half_extent, "Table half size (m)")->capture_default_str();
    app.add_option("--noise-sigma", options.render.noise_sigma, "Gaussian image noise (grey levels)")
        ->capture_default_str();
    app.add_option("--pose-error-deg", options.pose_error.rotation_deg,
                   "Per-view rotation error of the written poses (deg, random axis)")->capture_default_str();
    app.add_option("--pose-error-mm", pose_error_mm,
                   "Per-view camera-centre error of the written poses (mm, random direction)")->capture_default_str();
    app.add_option("--hand-eye-deg", options.pose_error.hand_eye_rotation_deg,
                   "Shared hand-eye rotation offset (deg)")->capture_default_str();
    app.add_option("--hand-eye-mm", hand_eye_mm, "Shared hand-eye translation offset (mm)")->capture_default_str();
    app.add_option("--mask-grow", options.silhouette_error.grow_px,
                   "Silhouette error: dilate (>0) or erode (<0) written masks by N pixels");
    app.add_option("--mask-flip", options.silhouette_error.boundary_flip_probability,
                   "Silhouette error: flip probability of mask boundary pixels");
    app.add_option("--mask-blobs", options.silhouette_error.spurious_blobs,
                   "Silhouette error: number of spurious blobs per mask");
    app.add_option("--seed", options.seed, "Random seed (noise, pose errors)")->capture_default_str();
    app.add_option("--resolution", object_options.resolution, "Segments around built-in shapes")
        ->capture_default_str();
    app.add_option("--scale", object_options.scale, "Uniform object scale")->capture_default_str();
    app.add_option("--offset", offset, "Object xy position on the table: x,y (m)")->delimiter(',')->expected(2);
    app.add_option("--yaw", object_options.yaw_deg, "Object rotation about the vertical (deg)")->capture_default_str();
    fvg::AddThreadsOption(app, options.render.threads, "rendering");
    app.add_option("--antialias", options.render.supersampling,
                   "Image antialiasing: N x N rays per pixel (masks stay exact)")->capture_default_str();
    app.add_flag("--shadows", scene.shadows, "Cast the object's shadow (one shadow ray per lit point)");
    app.add_flag("--depth", options.write_depth, "Also write depth/view_XXX.png (16-bit, 0.1 mm)");
  };

  auto run = [&] {
    if (!offset.empty()) object_options.offset_xy = {offset[0], offset[1]};
    fvg::ParseOptionValues([&] {
      std::string why;
      fvg::Require(object_options.Check(&why), "object options: ", why);
      scene.texture.kind = fvg::ParseTextureKind(texture);
      scene.table_texture.kind = fvg::ParseTextureKind(table_texture);
    });
    const fvg::TriangleMesh mesh = fvg::MakeObject(object, object_options);
    scene.object = mesh;
    scene.table_texture.cell_size = 2.0 * scene.texture.cell_size;
    scene.table_texture.contrast = 0.6;

    options.intrinsics = fvg::DefaultIntrinsics(width, height, fx);
    if (fy > 0) options.intrinsics.fy = fy;
    if (!distortion.empty()) options.intrinsics.distortion = distortion;
    std::string why;
    fvg::RequireOption(options.intrinsics.IsValid(&why), "camera (--width, --height, --fx, --fy, --distortion): ", why);
    options.pose_error.translation_m = pose_error_mm * 1e-3;
    options.pose_error.hand_eye_translation_m = hand_eye_mm * 1e-3;
    fvg::RequireOption(options.Check(&why), "", why);  // before anything is written
    stations.include_top = !no_top;
    if (layout == "paper") fvg::RequireOption(stations.Check(&why), "stations: ", why);

    const Eigen::Vector3d lo = mesh.BoundingMin(), hi = mesh.BoundingMax();
    const Eigen::Vector3d target =
        center.empty() ? Eigen::Vector3d(0.5 * (lo + hi)) : Eigen::Vector3d(center[0], center[1], center[2]);
    std::vector<fvg::Station> poses;
    if (layout == "paper") {
      poses = fvg::PaperStations(stations, target);
    } else {
      poses = fvg::SphereStations(sphere_views, stations.distance, target);
    }
    const std::filesystem::path dir = fvg::OpenOutputFolder(out);  // --out changes only on success
    fvg::LogInfo(object + ": " + std::to_string(mesh.faces.size()) + " triangles, " +
                 std::to_string(poses.size()) + " views of " + std::to_string(width) + "x" +
                 std::to_string(height));
    fvg::Stopwatch build_time;
    const fvg::Renderer renderer(scene);
    const double build_ms = build_time.ElapsedMs();
    options.scene_description = fvg::Json{{"object", object},
                                          {"triangles", mesh.faces.size()},
                                          {"layout", layout},
                                          {"center", fvg::ToJson(target)},
                                          {"resolution", object_options.resolution},
                                          {"scale", object_options.scale},
                                          {"yaw_deg", object_options.yaw_deg},
                                          {"offset_xy", {object_options.offset_xy.x(), object_options.offset_xy.y()}}};
    if (layout == "paper") {
      options.scene_description["stations"] =
          fvg::Json{{"n1", stations.n1}, {"n2", stations.n2}, {"alpha1_deg", stations.alpha1_deg},
                    {"alpha2_deg", stations.alpha2_deg},
                    {"r1", stations.r1 > 0 ? stations.r1 : stations.distance * std::sin(stations.alpha1_deg * std::numbers::pi / 180)},
                    {"r2", stations.r2 > 0 ? stations.r2 : stations.distance * std::sin(stations.alpha2_deg * std::numbers::pi / 180)},
                    {"distance", stations.distance}, {"top", stations.include_top}};
    }
    const fvg::RenderDatasetSummary summary = fvg::RenderDataset(renderer, poses, options, dir);
    fvg::Json json = summary.ToJson();
    json["object"] = object;
    json["triangles"] = mesh.faces.size();
    json["width"] = width;
    json["height"] = height;
    json["tree_build_ms"] = build_ms;
    json["time_ms"] = summary.total_ms + build_ms;
    json["dataset"] = (out / "dataset.json").string();
    fvg::WriteSummary(dir, "fvg-render", json);
    char line[160];
    std::snprintf(line, sizeof(line), "%zu views, %.2f Mrays/s, %.0f ms", summary.views,
                  summary.rays_per_second / 1e6, summary.total_ms + build_ms);
    fvg::LogInfo(line);
  };
  return fvg::RunApp("fvg-render", "Render a synthetic dataset (object on a table, paper camera stations)",
                     argc, argv, configure, run);
}
