#pragma once
// Internal: the per-view fields of VisualHullTest (hull_internal.h's HullView) built in work
// proportional to the silhouette's outline and its bounding box, not to the image.
//
// What is exact (the same values as the dense reference, BuildFieldsDense in
// visual_hull_test.cpp, which runs OpenCV's distance transforms over the whole image):
//  - phi inside the silhouette (and on the object frame): an exact Euclidean transform over the
//    mask's bounding box + 1 px (the nearest background pixel of an object pixel always has an
//    object 4-neighbour, so it lies in that box);
//  - phi outside where the distance to the object is at most kFieldBandPx: an exact transform
//    over the bounding box + kFieldBandPx. Farther out phi is max(Chebyshev distance to the
//    bounding box, kFieldBandPx) (capped by the distance to the frame when the frame is
//    object): a lower bound of the distance that is 1-Lipschitz like it, so classification,
//    margins and safe steps stay valid (safe steps there are shorter than the exact ones);
//  - the blurred mask, margins, outline sets and sub-cells on the tiles within 16 px of a
//    change of the padded coverage (elsewhere the mask is constant and so are they), in the
//    reference's row-major order.
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "hull_internal.h"

namespace fvg::recon_detail {

// Distances of the outside field beyond which phi is a lower bound rather than exact.
constexpr int kFieldBandPx = 32;

// Exact squared Euclidean distance transform (Meijster, Roerdink, Hesselink 2000) in integers:
// out (CV_32S, size of `feature`) = the smallest squared distance from each pixel to a pixel
// with feature != 0; >= (rows + cols)^2 when there is none. With cap >= 0 only distances up to
// `cap` are computed: out is exact where the squared distance is <= cap^2 and some value
// > cap^2 elsewhere (the work then follows the pixels within cap of a feature column).
void SquaredDistanceTransform(const cv::Mat& feature, cv::Mat* out, int cap = -1);

// The exact signed distance field of a padded mask (CV_8UC1, non-zero = object): at a
// background pixel (distance to the nearest object pixel) - 0.5, at an object pixel
// -((distance to the nearest background pixel) - 0.5); CV_32F. OpenCV's precise transform.
cv::Mat ExactSignedDistanceField(const cv::Mat& padded);

// The classification is exactly "bilinear blurred >= 0.5" (the phi margins only shortcut it).
// On any axis-aligned sub-rectangle of a cell a bilinear patch takes its extremes at the
// corners, so a sub-cell (1 / HullView::kContourSubdivision px) whose corners are all >= 0.5
// (all < 0.5) holds no boundary point; appends the centres (image pixels) of the others (with
// 1e-9 of slack for rounding) of the padded cells (x, y), x in [x_begin, x_end), of `blurred`,
// whose element (0, 0) is padded pixel `origin`.
void AppendContourCells(const cv::Mat& blurred, cv::Point origin, int y, int x_begin, int x_end, std::vector<float>* xs,
                        std::vector<float>* ys);

// Fills v.phi_q / phi_data / phi_stride and, with `subpixel`, blurred, margins, contour
// sub-cells and edge pixels; the outline sets for the polar tables either way. v.phi (the
// float field) is left empty (VisualHullTest::SignedDistanceField computes it on first use).
void BuildFieldsBanded(HullView& v, const cv::Mat& coverage, const cv::Mat& binary, std::uint8_t frame_value,
                       bool subpixel, double sigma);

}  // namespace fvg::recon_detail
