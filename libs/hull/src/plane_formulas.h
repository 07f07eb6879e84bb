#pragma once
// Private header of libs/hull: the planes of the exact hull, one formula per kind of plane for
// every number type (double, CGAL::Interval_nt, CGAL::Mpzf, EPECK's lazy FT). Every algorithm
// builds its planes from the same input doubles through these templates, so their exact values
// agree by construction (the per-face algorithm's direct exact points rely on it).
//
// A plane is n.X + h = 0. Orientation conventions:
//  - cone face of view j through the centre C spanned by the ray directions d_a, d_b (polygon
//    edge from vertex a to vertex b): n = d_a x d_b, h = -n.C; the region of a non-inverted view
//    lies on the side n.(X - C) > 0 (polygons keep their region on the left);
//  - box, near and frustum planes: outward normal, the solid side is n.X + h <= 0.
#include <Eigen/Core>
#include <array>

namespace fvg::hull_detail {

template <class T>
using Vec3 = std::array<T, 3>;

template <class T>
struct PlaneCoefficients {
  Vec3<T> n;
  T h;
};

template <class T>
Vec3<T> ToVec3(const Eigen::Vector3d& v) {
  return {T(v.x()), T(v.y()), T(v.z())};
}

template <class T>
Vec3<T> Cross(const Vec3<T>& a, const Vec3<T>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

template <class T>
T Dot(const Vec3<T>& a, const Vec3<T>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

template <class T>
Vec3<T> Negated(const Vec3<T>& a) {
  return {-a[0], -a[1], -a[2]};
}

// Cone face: the plane through `center` spanned by the world ray directions `da`, `db`.
template <class T>
PlaneCoefficients<T> ConePlane(const Eigen::Vector3d& da, const Eigen::Vector3d& db, const Eigen::Vector3d& center) {
  PlaneCoefficients<T> p;
  p.n = Cross(ToVec3<T>(da), ToVec3<T>(db));
  p.h = -Dot(p.n, ToVec3<T>(center));
  return p;
}

// The two wedge planes of a cone face (both through the centre, perpendicular to the face):
// for X - C = alpha d_a + beta d_b in the face's plane, (X - C).g_a = alpha |n|^2 with
// g_a = d_b x n (its plane contains ray b) and (X - C).g_b = beta |n|^2 with g_b = n x d_a (its
// plane contains ray a). The wedge (the face proper) is alpha, beta >= 0.
template <class T>
std::array<PlaneCoefficients<T>, 2> WedgePlanes(const Eigen::Vector3d& da, const Eigen::Vector3d& db,
                                                const Eigen::Vector3d& center) {
  const Vec3<T> a = ToVec3<T>(da), b = ToVec3<T>(db), c = ToVec3<T>(center);
  const Vec3<T> n = Cross(a, b);
  std::array<PlaneCoefficients<T>, 2> w;
  w[0].n = Cross(b, n);
  w[0].h = -Dot(w[0].n, c);
  w[1].n = Cross(n, a);
  w[1].h = -Dot(w[1].n, c);
  return w;
}

// Face of the axis-aligned box on `axis`: the max face (`upper`) has normal +e_axis and
// h = -max, the min face -e_axis and h = min.
template <class T>
PlaneCoefficients<T> BoxPlane(int axis, bool upper, double min_value, double max_value) {
  PlaneCoefficients<T> p;
  p.n = {T(0.0), T(0.0), T(0.0)};
  p.n[axis] = T(upper ? 1.0 : -1.0);
  p.h = T(upper ? -max_value : min_value);
  return p;
}

// Near plane of a camera: the solid side is a.(X - C) >= near (a the optical axis), outward
// n = -a, h = a.C + near.
template <class T>
PlaneCoefficients<T> NearPlane(const Eigen::Vector3d& axis, const Eigen::Vector3d& center, double near_depth) {
  PlaneCoefficients<T> p;
  const Vec3<T> a = ToVec3<T>(axis);
  p.n = Negated(a);
  p.h = Dot(a, ToVec3<T>(center)) + T(near_depth);
  return p;
}

// Side of the image frustum through the corner directions d_k, d_k+1 (the image on the left of
// each consecutive pair): outward n = -(d_k x d_k+1), h = (d_k x d_k+1).C.
template <class T>
PlaneCoefficients<T> FrustumPlane(const Eigen::Vector3d& corner_k, const Eigen::Vector3d& corner_k1,
                                  const Eigen::Vector3d& center) {
  const Vec3<T> m = Cross(ToVec3<T>(corner_k), ToVec3<T>(corner_k1));
  PlaneCoefficients<T> p;
  p.n = Negated(m);
  p.h = Dot(m, ToVec3<T>(center));
  return p;
}

}  // namespace fvg::hull_detail
