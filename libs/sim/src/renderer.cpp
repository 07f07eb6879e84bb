// The only file that includes CGAL's AABB tree (compile cost ~14 s CPU): everything else sees the
// pimpl in renderer.h.
#include "fvg/sim/renderer.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <iterator>
#include <limits>
#include <vector>

#include "fvg/core/error.h"
#include "fvg/core/limits.h"
#include "fvg/core/progress.h"

namespace fvg {
namespace {

// Exact predicates: the ray-triangle tests are watertight, so a ray through a shared edge or
// vertex never slips between two triangles (with plain doubles, Simple_cartesian, a torus seen
// from the top showed such pinholes in its mask). The hit itself is recomputed below in Eigen.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = Kernel::Triangle_3;
using TriangleIterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using BaseTraits = CGAL::AABB_traits<Kernel, Primitive>;

// CGAL's first-hit search with two robustness fixes, so that a ray through a shared vertex or
// edge never slips through a closed surface:
//  - the ray/box distance (a floating-point slab test in CGAL) runs on boxes grown by a tiny
//    relative margin: a ray that touches a box exactly at a vertex lying on its face was culled;
//  - the ray/triangle test is the exact predicate do_intersect wherever a floating-point test is
//    not clear by a margin, and the hit point is computed from the triangle's plane (CGAL's
//    inexact intersection construction can come back empty where the predicate says "yes").
class RobustTraits : public BaseTraits {
 public:
  using Bounding_box = BaseTraits::Bounding_box;
  using FT = Kernel::FT;

  class Intersection {
   public:
    template <typename Query>
    boost::optional<typename BaseTraits::template Intersection_and_primitive_id<Query>::Type> operator()(
        const Query& query, const Primitive& primitive) const {
      const Triangle& triangle = *primitive.id();
      const Kernel::Vector_3 d = query.to_vector();
      const Kernel::Point_3 o = query.source();
      // Fast path (Moller-Trumbore in doubles) when the answer is clear by a margin; the exact
      // predicate decides only near edges and vertices.
      const Kernel::Vector_3 e1 = triangle[1] - triangle[0], e2 = triangle[2] - triangle[0];
      const Kernel::Vector_3 p = CGAL::cross_product(d, e2);
      const double det = e1 * p;
      double t = 0.0;
      bool decided = false;
      // Trusted only when the ray is not grazing the plane (|sin| > 1e-6): then u, v, t carry
      // errors far below the margin.
      if (std::abs(det) > 1e-6 * std::sqrt(e1.squared_length() * e2.squared_length() * d.squared_length())) {
        const Kernel::Vector_3 s = o - triangle[0];
        const double u = (s * p) / det;
        const Kernel::Vector_3 q = CGAL::cross_product(s, e1);
        const double v = (d * q) / det;
        t = (e2 * q) / det;
        constexpr double kMargin = 1e-7;
        if (u < -kMargin || v < -kMargin || u + v > 1.0 + kMargin || t < -kMargin) return boost::none;
        decided = u > kMargin && v > kMargin && u + v < 1.0 - kMargin && t > kMargin;
      }
      if (!decided) {
        if (!CGAL::do_intersect(query, triangle)) return boost::none;
        const Kernel::Vector_3 n = CGAL::cross_product(e1, e2);
        const double denom = n * d;
        if (std::abs(denom) > 1e-300) {
          t = (n * (triangle[0] - o)) / denom;
        } else {  // ray in the triangle's plane (grazing): nearest vertex
          t = std::numeric_limits<double>::infinity();
          for (int k = 0; k < 3; ++k) t = std::min(t, ((triangle[k] - o) * d) / (d * d));
        }
      }
      t = std::max(t, 0.0);
      using Result = typename BaseTraits::template Intersection_and_primitive_id<Query>::Type;
      return Result(typename Result::first_type(o + t * d), primitive.id());
    }
  };
  Intersection intersection_object() const { return Intersection(); }

  struct Intersection_distance {
    boost::optional<FT> operator()(const Kernel::Ray_3& ray, const Bounding_box& bbox) const {
      double t_near = -std::numeric_limits<double>::max(), t_far = std::numeric_limits<double>::max();
      const Kernel::Point_3 source = ray.source();
      const Kernel::Vector_3 direction = ray.to_vector();
      for (int i = 0; i < 3; ++i) {
        const double margin = 1e-9 * (std::abs(bbox.min(i)) + std::abs(bbox.max(i)) + 1e-3);
        const double lo = bbox.min(i) - margin, hi = bbox.max(i) + margin;
        const double s = source[i], d = direction[i];
        if (d == 0.0) {
          if (s < lo || s > hi) return boost::none;
        } else {
          const double t1 = (lo - s) / d, t2 = (hi - s) / d;
          t_near = std::max(t_near, std::min(t1, t2));
          t_far = std::min(t_far, std::max(t1, t2));
          if (t_near > t_far || t_far < 0.0) return boost::none;
        }
      }
      return FT(std::max(t_near, 0.0));
    }
  };
  Intersection_distance intersection_distance_object() const { return Intersection_distance(); }
};
using Tree = CGAL::AABB_tree<RobustTraits>;

Kernel::Point_3 ToPoint(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

struct Renderer::Impl {
  Scene scene;
  std::vector<Triangle> triangles;  // non-degenerate faces only
  std::vector<int> triangle_face;   // face index of each triangle
  Tree tree;
  CGAL::Bbox_3 root_box;
  std::vector<Eigen::Vector3d> face_normals;                 // unit (zero for degenerate)
  std::vector<std::array<Eigen::Vector3d, 3>> corner_normals;  // smooth shading with creases
  Eigen::Vector3d light;                                     // unit

  explicit Impl(Scene s) : scene(std::move(s)) {
    std::string why;
    if (!scene.Check(&why)) throw Error("scene: " + why);
    const auto& mesh = scene.object;
    triangles.reserve(mesh.faces.size());
    face_normals.reserve(mesh.faces.size());
    for (const auto& f : mesh.faces) {
      const Eigen::Vector3d& a = mesh.vertices[f[0]];
      const Eigen::Vector3d& b = mesh.vertices[f[1]];
      const Eigen::Vector3d& c = mesh.vertices[f[2]];
      const Triangle triangle(ToPoint(a), ToPoint(b), ToPoint(c));
      // Degenerate (zero-area) faces cannot be hit and violate CGAL's preconditions: left out.
      if (!triangle.is_degenerate()) {
        triangles.push_back(triangle);
        triangle_face.push_back(static_cast<int>(face_normals.size()));
      }
      const Eigen::Vector3d n = (b - a).cross(c - a);
      face_normals.push_back(n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero());
    }
    Require(!triangles.empty(), "scene: the object has no triangle of non-zero area");
    tree.rebuild(triangles.begin(), triangles.end());
    tree.build();  // build now: queries from several threads must not race on a lazy build
    root_box = tree.bbox();
    ComputeCornerNormals();
    light = scene.light_direction.normalized();
  }

  void ComputeCornerNormals() {
    const auto& mesh = scene.object;
    std::vector<std::vector<int>> faces_of_vertex(mesh.vertices.size());
    std::vector<double> area(mesh.faces.size());
    for (std::size_t fi = 0; fi < mesh.faces.size(); ++fi) {
      const auto& f = mesh.faces[fi];
      for (int v : f) faces_of_vertex[v].push_back(static_cast<int>(fi));
      area[fi] = 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                           .cross(mesh.vertices[f[2]] - mesh.vertices[f[0]])
                           .norm();
    }
    const double cos_crease = std::cos(scene.crease_angle_deg * 3.14159265358979323846 / 180.0);
    corner_normals.resize(mesh.faces.size());
    for (std::size_t fi = 0; fi < mesh.faces.size(); ++fi) {
      const Eigen::Vector3d& nf = face_normals[fi];
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (int g : faces_of_vertex[mesh.faces[fi][k]]) {
          if (face_normals[g].dot(nf) >= cos_crease) sum += area[g] * face_normals[g];
        }
        corner_normals[fi][k] = sum.norm() > 0 ? Eigen::Vector3d(sum.normalized()) : nf;
      }
    }
  }

  std::optional<RayHit> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction) const {
    const Kernel::Ray_3 ray(ToPoint(origin), Kernel::Vector_3(direction.x(), direction.y(), direction.z()));
    // Most rays of a view miss the object: reject them on the root box before CGAL's search
    // (which allocates a priority queue per query).
    if (!RobustTraits::Intersection_distance()(ray, root_box)) return std::nullopt;
    const auto id = tree.first_intersected_primitive(ray);
    if (!id) return std::nullopt;
    const int face = triangle_face[*id - triangles.begin()];
    const auto& f = scene.object.faces[face];
    const Eigen::Vector3d& a = scene.object.vertices[f[0]];
    const Eigen::Vector3d& b = scene.object.vertices[f[1]];
    const Eigen::Vector3d& c = scene.object.vertices[f[2]];
    // Moller-Trumbore for the distance and barycentric coordinates (no culling).
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const Eigen::Vector3d p = direction.cross(e2);
    const double det = e1.dot(p);
    double t, u, v;
    if (std::abs(det) > 1e-300) {
      const Eigen::Vector3d s = origin - a;
      u = s.dot(p) / det;
      const Eigen::Vector3d q = s.cross(e1);
      v = direction.dot(q) / det;
      t = e2.dot(q) / det;
    } else {  // ray in the triangle's plane (grazing): take the nearest vertex
      t = std::min({(a - origin).dot(direction), (b - origin).dot(direction), (c - origin).dot(direction)});
      u = v = 1.0 / 3.0;
    }
    u = std::clamp(u, 0.0, 1.0);
    v = std::clamp(v, 0.0, 1.0 - u);
    RayHit hit;
    hit.face = face;
    hit.distance = std::max(t, 0.0);
    hit.point = origin + hit.distance * direction;
    const auto& cn = corner_normals[face];
    Eigen::Vector3d n = (1.0 - u - v) * cn[0] + u * cn[1] + v * cn[2];
    if (n.norm() < 1e-12) n = face_normals[face];
    n.normalize();
    if (n.dot(direction) > 0) n = -n;  // two-sided: meshes of unknown orientation still shade
    hit.normal = n;
    return hit;
  }

  // Lambert + ambient; with Scene::shadows, a point whose ray toward the light meets the object
  // gets the ambient term only.
  double Shade(const Eigen::Vector3d& point, const Eigen::Vector3d& normal) const {
    const double lambert = normal.dot(light);
    if (lambert <= 0) return scene.ambient;
    if (scene.shadows && InShadow(point + 1e-7 * normal)) return scene.ambient;
    return scene.ambient + (1.0 - scene.ambient) * lambert;
  }

  bool InShadow(const Eigen::Vector3d& point) const {
    const Kernel::Ray_3 ray(ToPoint(point), Kernel::Vector_3(light.x(), light.y(), light.z()));
    if (!RobustTraits::Intersection_distance()(ray, root_box)) return false;
    return tree.do_intersect(ray);
  }
};

Renderer::Renderer(Scene scene) : impl_(std::make_unique<Impl>(std::move(scene))) {}
Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const Scene& Renderer::scene() const { return impl_->scene; }

std::optional<RayHit> Renderer::CastObject(const Ray& ray) const {
  return impl_->Cast(ray.origin, ray.direction.normalized());
}

bool RenderOptions::Check(std::string* why) const {
  if (!(noise_sigma >= 0 && std::isfinite(noise_sigma))) {
    if (why) *why = "noise sigma must be >= 0";
    return false;
  }
  if (threads < 0) {
    if (why) *why = "threads must be >= 0";
    return false;
  }
  if (!limits::kThreads.Allows(threads)) {
    if (why) *why = "threads: " + limits::kThreads.Message(threads);
    return false;
  }
  if (supersampling < 1 || supersampling > 8) {
    if (why) *why = "supersampling must be in [1, 8]";
    return false;
  }
  return true;
}

RenderedView Renderer::RenderView(const Camera& camera, const RenderOptions& options) const {
  std::string why;
  if (!options.Check(&why)) throw Error("render options: " + why);
  if (!camera.IsValid(&why)) throw Error("render camera: " + why);
  const Impl& impl = *impl_;
  const Scene& scene = impl.scene;
  const CameraIntrinsics& K = camera.intrinsics;
  const int width = K.width, height = K.height;
  Stopwatch stopwatch;

  RenderedView view;
  view.image.create(height, width, CV_8UC3);
  view.mask.create(height, width, CV_8UC1);
  if (options.with_depth) view.depth.create(height, width, CV_32FC1);
  const Eigen::Matrix3d world_from_cam = camera.cam_from_world.RotationMatrix().transpose();
  const Eigen::Vector3d origin = camera.Center();
  const Eigen::Vector3d axis = world_from_cam.col(2);
  std::atomic<std::size_t> object_pixels{0};

  auto to_bgr = [](const Eigen::Vector3d& rgb, unsigned char* out) {
    for (int c = 0; c < 3; ++c) {
      out[2 - c] = static_cast<unsigned char>(std::lround(std::clamp(rgb[c], 0.0, 1.0) * 255.0));
    }
  };

  struct Sample {
    Eigen::Vector3d rgb;
    bool object = false;
    double depth = 0.0;  // camera z of the first surface, 0 for background
  };
  // Traces the ray through image point (x, y) (pixel units, (0,0) = centre of the top-left pixel).
  auto trace = [&](double x, double y) {
    const Eigen::Vector2d xy = K.NormalizedFromImage(Eigen::Vector2d(x, y));
    const Eigen::Vector3d direction = (world_from_cam * Eigen::Vector3d(xy.x(), xy.y(), 1.0)).normalized();
    const auto object_hit = impl.Cast(origin, direction);
    // Table: plane z = 0 within the square |x|, |y| <= half extent.
    double table_t = -1.0;
    if (scene.show_table && std::abs(direction.z()) > 1e-12) {
      const double t = -origin.z() / direction.z();
      if (t > 0) {
        const Eigen::Vector3d p = origin + t * direction;
        if (std::abs(p.x()) <= scene.table_half_extent && std::abs(p.y()) <= scene.table_half_extent) table_t = t;
      }
    }
    Sample sample;
    double hit_t = 0.0;
    sample.object = object_hit && (table_t < 0 || object_hit->distance <= table_t);
    if (sample.object) {
      hit_t = object_hit->distance;
      sample.rgb = scene.object_rgb * (scene.texture.Factor(object_hit->point) * impl.Shade(object_hit->point, object_hit->normal));
    } else if (table_t > 0) {
      hit_t = table_t;
      const Eigen::Vector3d p = origin + table_t * direction;
      const Eigen::Vector3d n(0, 0, origin.z() >= 0 ? 1.0 : -1.0);
      sample.rgb = scene.table_rgb * (scene.table_texture.Factor(p) * impl.Shade(p, n));
    } else {
      sample.rgb = scene.background_rgb;
    }
    sample.depth = hit_t > 0 ? hit_t * direction.dot(axis) : 0.0;
    return sample;
  };
  const int ss = options.supersampling;
  std::atomic<std::size_t> extra_rays{0};

  auto render_rows = [&](int row_begin, int row_end) {
    std::size_t local_object = 0, local_extra = 0;
    for (int v = row_begin; v < row_end; ++v) {
      auto* image_row = view.image.ptr<unsigned char>(v);
      auto* mask_row = view.mask.ptr<unsigned char>(v);
      float* depth_row = options.with_depth ? view.depth.ptr<float>(v) : nullptr;
      for (int u = 0; u < width; ++u) {
        // Mask and depth always from the pixel-centre ray (exact, no antialiasing).
        const Sample centre = trace(u, v);
        Eigen::Vector3d rgb = centre.rgb;
        if (ss > 1) {  // image only: mean of ss x ss stratified sub-pixel rays
          rgb.setZero();
          for (int j = 0; j < ss; ++j)
            for (int i = 0; i < ss; ++i)
              rgb += trace(u - 0.5 + (i + 0.5) / ss, v - 0.5 + (j + 0.5) / ss).rgb;
          rgb /= ss * ss;
          local_extra += ss * ss;
        }
        to_bgr(rgb, image_row + 3 * u);
        mask_row[u] = centre.object ? 255 : 0;
        local_object += centre.object;
        if (depth_row) depth_row[u] = static_cast<float>(centre.depth);
      }
    }
    object_pixels += local_object;
    extra_rays += local_extra;
  };

  if (options.threads == 1) {
    render_rows(0, height);
  } else {
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, height, 4), [&](const tbb::blocked_range<int>& r) {
        render_rows(r.begin(), r.end());
      });
    });
  }
  view.rays_cast = static_cast<std::size_t>(width) * height + extra_rays.load();
  view.object_pixels = object_pixels.load();

  if (options.noise_sigma > 0) {
    cv::Mat noise(height, width, CV_32FC3);
    cv::RNG rng(options.noise_seed);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, options.noise_sigma);
    cv::Mat image_f;
    view.image.convertTo(image_f, CV_32FC3);
    image_f += noise;
    image_f.convertTo(view.image, CV_8UC3);  // saturating
  }
  view.time_ms = stopwatch.ElapsedMs();
  return view;
}

}  // namespace fvg
