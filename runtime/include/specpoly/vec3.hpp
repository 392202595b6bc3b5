// A minimal 3-vector for the runtime's geometry; generic over the scalar type.
#pragma once

#include <cmath>

namespace specpoly {

template <typename Scalar>
struct Vec3 {
  Scalar x{}, y{}, z{};

  Scalar& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }
  const Scalar& operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }

  template <typename Other>
  static Vec3 from(const Vec3<Other>& v) {
    return {Scalar(v.x), Scalar(v.y), Scalar(v.z)};
  }
};

template <typename S>
Vec3<S> operator+(const Vec3<S>& a, const Vec3<S>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename S>
Vec3<S> operator-(const Vec3<S>& a, const Vec3<S>& b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <typename S>
Vec3<S> operator-(const Vec3<S>& a) {
  return {-a.x, -a.y, -a.z};
}
template <typename S>
Vec3<S> operator*(const Vec3<S>& a, S s) {
  return {a.x * s, a.y * s, a.z * s};
}
template <typename S>
Vec3<S> operator*(S s, const Vec3<S>& a) {
  return a * s;
}
template <typename S>
S dot(const Vec3<S>& a, const Vec3<S>& b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <typename S>
Vec3<S> cross(const Vec3<S>& a, const Vec3<S>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename S>
S length(const Vec3<S>& a) {
  using std::sqrt;
  return sqrt(dot(a, a));
}
template <typename S>
Vec3<S> normalize(const Vec3<S>& a) {
  return a * (S(1) / length(a));
}
template <typename S>
Vec3<S> barycentric(const Vec3<S>& p0, const Vec3<S>& p1, const Vec3<S>& p2, S u, S v) {
  return p0 + (p1 - p0) * u + (p2 - p0) * v;
}

}  // namespace specpoly
