// Fresnel reflectance of smooth dielectric and conductor interfaces (unpolarised light).
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>

#include "specpoly/render/scene.hpp"

namespace specpoly::render {

// Reflectance for light arriving at cos_i (> 0) from the side of index n_i onto index n_t,
// eta = n_t / n_i; 1 beyond the critical angle.
inline double fresnel_dielectric(double cos_i, double eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin2_t = (1 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1) return 1;
  const double cos_t = std::sqrt(1 - sin2_t);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

// Reflectance of a conductor of complex index eta + i k, from a medium of index 1.
inline double fresnel_conductor(double cos_i, double eta, double k) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const std::complex<double> n(eta, k);
  const std::complex<double> sin2_t = (1 - cos_i * cos_i) / (n * n);
  const std::complex<double> cos_t = std::sqrt(1.0 - sin2_t);
  const std::complex<double> rs = (cos_i - n * cos_t) / (cos_i + n * cos_t);
  const std::complex<double> rp = (n * cos_i - cos_t) / (n * cos_i + cos_t);
  return 0.5 * (std::norm(rs) + std::norm(rp));
}

// Per-channel reflectance of a conductor material (a perfect mirror: 1), times its specular scale.
inline Vec conductor_reflectance(const Material& m, double cos_i) {
  Vec r = m.specular;
  if (m.complex_ior)
    for (int c = 0; c < 3; ++c)
      r[c] *= fresnel_conductor(cos_i, m.eta[c] / m.ext_ior, m.k[c] / m.ext_ior);
  return r;
}

// Reflectance of a dielectric material for light arriving from the front (the outside, ext_ior)
// or from behind.
inline double dielectric_reflectance(const Material& m, double cos_i, bool from_front) {
  return fresnel_dielectric(cos_i, from_front ? m.int_ior / m.ext_ior : m.ext_ior / m.int_ior);
}

}  // namespace specpoly::render
