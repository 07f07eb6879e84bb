// fvg_hull: silhouette polygons, the exact polyhedral visual hull, voxel carving.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "fvg/hull/exact_hull.h"
#include "fvg/hull/polygons.h"
#include "fvg/hull/voxel_carving.h"

namespace fvg::python {

void BindHull(py::module_& m) {
  py::class_<HullPolygon>(m, "HullPolygon")
      .def_property_readonly("points", [](py::object self) { return PointsView(self.cast<const HullPolygon&>().points, self); },
                             "(N, 2) ideal-pinhole pixel coordinates.")
      .def_readonly("is_hole", &HullPolygon::is_hole);
  py::class_<ViewPolygons>(m, "ViewPolygons", "One view's silhouette region as polygons, with its camera.")
      .def_readonly("camera", &ViewPolygons::camera)
      .def_readonly("polygons", &ViewPolygons::polygons)
      .def_readonly("inverted", &ViewPolygons::inverted, "The polygons bound the background.")
      .def_readonly("touches_border", &ViewPolygons::touches_border)
      .def("num_edges", &ViewPolygons::NumEdges)
      .def(
          "contains",
          [](const ViewPolygons& view, const DoubleArray& points) {
            const auto p = ArrayToPoints3(points, "points");
            std::vector<std::uint8_t> inside(p.size());
            for (std::size_t i = 0; i < p.size(); ++i) inside[i] = view.Contains(p[i]);
            return VectorToArray(std::move(inside)).attr("astype")("bool");
          },
          py::arg("points"), "(N,) bool: world points inside this view's region.");

  auto polygon_options = OptionsClass<SilhouettePolygonOptions>(m, "SilhouettePolygonOptions");
  polygon_options.def_readwrite("simplify_px", &SilhouettePolygonOptions::simplify_px)
      .def_readwrite("outside_image", &SilhouettePolygonOptions::outside_image)
      .def_readwrite("min_area_px", &SilhouettePolygonOptions::min_area_px)
      .def_readwrite("perturb_px", &SilhouettePolygonOptions::perturb_px);
  AddCheck(polygon_options, "polygon options: ");
  m.def(
      "polygons_from_mask",
      [](const Camera& camera, const ByteArray& mask, const SilhouettePolygonOptions& options) {
        const cv::Mat mat = ArrayToMat8(mask, "mask");
        py::gil_scoped_release release;
        return PolygonsFromMask(camera, mat, options);
      },
      py::arg("camera"), py::arg("mask"), py::arg("options") = SilhouettePolygonOptions(),
      "Polygons of a (H, W) uint8 mask (non-zero = object) in the ideal pinhole image of the camera.");

  py::class_<AxisBox>(m, "AxisBox")
      .def(py::init([](const Eigen::Vector3d& min, const Eigen::Vector3d& max) { return AxisBox{min, max}; }),
           py::arg("min"), py::arg("max"))
      .def_readwrite("min", &AxisBox::min)
      .def_readwrite("max", &AxisBox::max)
      .def("size", &AxisBox::Size)
      .def("is_valid", [](const AxisBox& box) { return box.IsValid(); })
      .def_static("around_sphere", &AxisBox::AroundSphere, py::arg("center"), py::arg("radius"),
                  py::arg("relative_margin") = 0.0, "The cube circumscribing a sphere (enlarged by a margin).");

  py::enum_<ExactHullAlgorithm>(m, "ExactHullAlgorithm")
      .value("VIEWING_EDGES", ExactHullAlgorithm::kViewingEdges,
             "viewing edges, triple points and face cycles (output-sensitive, default)")
      .value("FACES", ExactHullAlgorithm::kFaces, "per-face 2D arrangements (slower reference)")
      .value("COREFINEMENT", ExactHullAlgorithm::kCorefinement, "chained PMP corefinement (slowest reference)")
      .def(py::init(&ParseExactHullAlgorithm), py::arg("name"), "From 'viewing-edges', 'faces' or 'corefinement'.");
  py::implicitly_convertible<py::str, ExactHullAlgorithm>();
  auto hull_options = OptionsClass<ExactHullOptions>(m, "ExactHullOptions");
  hull_options.def_readwrite("algorithm", &ExactHullOptions::algorithm)
      .def_readwrite("num_threads", &ExactHullOptions::num_threads, "0 = all hardware threads.")
      .def_readwrite("order_by_area", &ExactHullOptions::order_by_area)
      .def_readwrite("fallback_to_corefinement", &ExactHullOptions::fallback_to_corefinement,
                     "FACES: the corefinement when the per-face mesh is not closed (status OK_AFTER_FALLBACK).");
  AddCheck(hull_options, "exact hull options: ");
  py::enum_<ExactHullStatus>(m, "ExactHullStatus")
      .value("OK", ExactHullStatus::kOk)
      .value("OK_AFTER_FALLBACK", ExactHullStatus::kOkAfterFallback)
      .value("EMPTY", ExactHullStatus::kEmpty)
      .value("NOT_CLOSED", ExactHullStatus::kNotClosed)
      .value("FAILED", ExactHullStatus::kFailed);
  py::class_<ExactHullSummary>(m, "ExactHullSummary")
      .def_readonly("algorithm", &ExactHullSummary::algorithm)
      .def_readonly("status", &ExactHullSummary::status)
      .def_readonly("message", &ExactHullSummary::message)
      .def_readonly("time_ms", &ExactHullSummary::time_ms)
      .def_readonly("volume", &ExactHullSummary::volume)
      .def_readonly("area", &ExactHullSummary::area)
      .def_readonly("num_vertices", &ExactHullSummary::num_vertices)
      .def_readonly("num_faces", &ExactHullSummary::num_faces)
      .def_readonly("open_edges", &ExactHullSummary::open_edges)
      .def_readonly("polygon_edges", &ExactHullSummary::polygon_edges)
      .def_readonly("viewing_edges", &ExactHullSummary::viewing_edges)
      .def_readonly("traced_edges", &ExactHullSummary::traced_edges)
      .def_readonly("exact_predicates", &ExactHullSummary::exact_predicates)
      .def_readonly("perturbed_predicates", &ExactHullSummary::perturbed_predicates)
      .def("ok", &ExactHullSummary::Ok);
  m.def(
      "exact_visual_hull",
      [](const std::vector<ViewPolygons>& views, const AxisBox& box, const ExactHullOptions& options) {
        ExactHullSummary summary;
        TriangleMesh mesh;
        {
          py::gil_scoped_release release;
          mesh = ComputeExactVisualHull(views, box, options, &summary);
        }
        return py::make_tuple(std::move(mesh), summary);
      },
      py::arg("views"), py::arg("box"), py::arg("options") = ExactHullOptions(),
      "The exact polyhedral visual hull of the views' polygons cut by the box: (mesh, summary). Empty or "
      "not-closed results are not errors: see summary.status and summary.message.");

  auto voxel_options = OptionsClass<VoxelCarvingOptions>(m, "VoxelCarvingOptions");
  voxel_options.def_readwrite("resolution", &VoxelCarvingOptions::resolution, "Grid points along the box's longest side.")
      .def_readwrite("refine_steps", &VoxelCarvingOptions::refine_steps,
                     "Bisection steps placing each surface vertex on the hull along its grid edge (0 = midpoint).")
      .def_readwrite("num_threads", &VoxelCarvingOptions::num_threads, "0 = all hardware threads.");
  AddCheck(voxel_options, "voxel carving options: ");
  py::class_<VoxelCarvingSummary>(m, "VoxelCarvingSummary")
      .def_property_readonly("grid", [](const VoxelCarvingSummary& s) { return py::make_tuple(s.nx, s.ny, s.nz); })
      .def_readonly("voxel_size", &VoxelCarvingSummary::voxel_size)
      .def_readonly("occupied", &VoxelCarvingSummary::occupied)
      .def_readonly("occupied_volume", &VoxelCarvingSummary::occupied_volume)
      .def_readonly("mesh_volume", &VoxelCarvingSummary::mesh_volume)
      .def_readonly("num_vertices", &VoxelCarvingSummary::num_vertices)
      .def_readonly("num_faces", &VoxelCarvingSummary::num_faces)
      .def_readonly("projections", &VoxelCarvingSummary::projections)
      .def_readonly("time_ms", &VoxelCarvingSummary::time_ms)
      .def_readonly("closed", &VoxelCarvingSummary::closed)
      .def_readonly("message", &VoxelCarvingSummary::message);
  m.def(
      "carve_voxels",
      [](const VisualHullTest& hull, const AxisBox& box, const VoxelCarvingOptions& options) {
        VoxelCarvingSummary summary;
        TriangleMesh mesh;
        {
          py::gil_scoped_release release;
          mesh = CarveVoxels(hull, box, options, &summary);
        }
        return py::make_tuple(std::move(mesh), summary);
      },
      py::arg("hull"), py::arg("box"), py::arg("options") = VoxelCarvingOptions(),
      "Voxel carving of the box with the hull test, surface by marching tetrahedra: (mesh, summary).");
}

}  // namespace fvg::python
