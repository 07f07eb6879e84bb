// fvg_silhouette: blob analysis (threshold, morphology, components, contours, centroid).
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "fvg/silhouette/silhouette.h"

namespace fvg::python {
namespace {

// The result outlives the input array: its mask must not view the array's memory.
Silhouette OwnMask(Silhouette silhouette) {
  if (!silhouette.mask.empty() && silhouette.mask.u == nullptr) silhouette.mask = silhouette.mask.clone();
  return silhouette;
}

}  // namespace

void BindSilhouette(py::module_& m) {
  py::enum_<ThresholdMode>(m, "ThresholdMode")
      .value("AUTO", ThresholdMode::kAuto, "difference to the border's background colour, Otsu + hysteresis")
      .value("FIXED", ThresholdMode::kFixed, "grey > threshold is object")
      .value("OTSU", ThresholdMode::kOtsu, "Otsu's threshold on the grey image")
      .value("COLOUR_KEY", ThresholdMode::kColourKey, "pixels near key_colour are background")
      .def(py::init(&ParseThresholdMode), py::arg("name"), "From 'auto', 'fixed', 'otsu' or 'colour-key'.");
  py::implicitly_convertible<py::str, ThresholdMode>();

  auto options = OptionsClass<SilhouetteOptions>(m, "SilhouetteOptions", "Blob analysis settings (stage 2).");
  options.def_readwrite("threshold_mode", &SilhouetteOptions::threshold_mode)
      .def_readwrite("threshold", &SilhouetteOptions::threshold, "FIXED: grey level 0..255.")
      .def_property(
          "key_colour",
          [](const SilhouetteOptions& o) { return py::make_tuple(o.key_colour[0], o.key_colour[1], o.key_colour[2]); },
          [](SilhouetteOptions& o, const std::array<double, 3>& bgr) { o.key_colour = cv::Scalar(bgr[0], bgr[1], bgr[2]); },
          "COLOUR_KEY: background colour (B, G, R).")
      .def_readwrite("key_tolerance", &SilhouetteOptions::key_tolerance)
      .def_readwrite("smoothing_px", &SilhouetteOptions::smoothing_px, "AUTO: Gaussian sigma of the difference image.")
      .def_readwrite("low_fraction", &SilhouetteOptions::low_fraction, "AUTO: hysteresis low level / high level.")
      .def_readwrite("min_contrast", &SilhouetteOptions::min_contrast, "AUTO: below this Otsu level there is no object.")
      .def_readwrite("invert", &SilhouetteOptions::invert)
      .def_readwrite("dilate_iterations", &SilhouetteOptions::dilate_iterations)
      .def_readwrite("erode_iterations", &SilhouetteOptions::erode_iterations)
      .def_readwrite("kernel_size", &SilhouetteOptions::kernel_size)
      .def_readwrite("min_blob_area", &SilhouetteOptions::min_blob_area)
      .def_readwrite("blob_fraction", &SilhouetteOptions::blob_fraction,
                     "Blobs of at least this fraction of the largest are kept (1: the largest only).")
      .def_readwrite("object_scale_px", &SilhouetteOptions::object_scale_px, "> 0: the scale of the relative cleaning.")
      .def_readwrite("closing_fraction", &SilhouetteOptions::closing_fraction, "Closing disc radius / object scale.")
      .def_readwrite("small_hole_fraction", &SilhouetteOptions::small_hole_fraction,
                     "Holes below this fraction of the object's area are filled.")
      .def_readwrite("margin_fraction", &SilhouetteOptions::margin_fraction, "Final dilation radius / object scale.")
      .def_readwrite("fill_holes", &SilhouetteOptions::fill_holes)
      .def_static("no_cleaning", &SilhouetteOptions::NoCleaning, "No morphology, no blob filtering, no hole filling, no margin.")
      .def_static("classic", &SilhouetteOptions::Classic, py::arg("mode"), py::arg("threshold"), py::arg("dilate"),
                  py::arg("erode"), "A threshold and dilate-then-erode alone, the largest blob (the dataset recipes' form).");
  AddCheck(options, "silhouette options: ");

  py::class_<Contour>(m, "Contour", "A contour polygon in pixel coordinates.")
      .def_property_readonly("points", [](py::object self) { return PointsView(self.cast<const Contour&>().points, self); },
                             "(N, 2) pixel coordinates (centres of boundary pixels).")
      .def_readonly("is_hole", &Contour::is_hole);

  py::class_<Silhouette>(m, "Silhouette", "Result of blob analysis; `mask` shares the result's buffer.")
      .def_property_readonly("mask", [](const Silhouette& s) { return MatToArray(s.mask); }, "(H, W) uint8, 0 / 255.")
      .def_readonly("centroid", &Silhouette::centroid, "By image moments of the mask (pixels).")
      .def_readonly("area_px", &Silhouette::area_px)
      .def_readonly("contours", &Silhouette::contours)
      .def_property_readonly("bbox", [](const Silhouette& s) { return py::make_tuple(s.bbox.x, s.bbox.y, s.bbox.width, s.bbox.height); },
                             "(x, y, width, height) of the object pixels.")
      .def_readonly("touches_border", &Silhouette::touches_border)
      .def("empty", &Silhouette::empty);

  m.def(
      "extract_silhouette",
      [](const ByteArray& image, const SilhouetteOptions& options) {
        const cv::Mat mat = ArrayToMat8(image, "image");
        py::gil_scoped_release release;
        return OwnMask(ExtractSilhouette(mat, options));
      },
      py::arg("image"), py::arg("options") = SilhouetteOptions(),
      "Thresholds an 8-bit grey, BGR or BGRA image and cleans it as the options say. An image without an object "
      "gives an empty Silhouette (area 0).");
  m.def(
      "analyze_mask",
      [](const ByteArray& mask, const SilhouetteOptions& cleaning) {
        const cv::Mat mat = ArrayToMat8(mask, "mask");
        py::gil_scoped_release release;
        return OwnMask(AnalyzeMask(mat, cleaning));
      },
      py::arg("mask"), py::arg("cleaning") = SilhouetteOptions(),
      "Analyses an existing mask (non-zero = object) with the morphological and blob filters of `cleaning` (pass "
      "SilhouetteOptions.no_cleaning() to keep it as given).");
}

}  // namespace fvg::python
