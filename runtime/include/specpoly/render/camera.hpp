// The pinhole camera: rays through pixel centres, and the pixel a world point lands in.
#pragma once

#include <cmath>

#include "specpoly/render/scene.hpp"

namespace specpoly::render {

class PinholeCamera {
 public:
  explicit PinholeCamera(const Camera& c) : origin_(c.origin), width_(c.width), height_(c.height) {
    forward_ = normalize(c.target - c.origin);
    right_ = normalize(cross(forward_, c.up));
    up_ = cross(right_, forward_);
    tan_x_ = std::tan(c.fov * M_PI / 360);
    tan_y_ = tan_x_ * height_ / width_;
  }

  const Vec& origin() const { return origin_; }
  int width() const { return width_; }
  int height() const { return height_; }

  // Direction (not unit) through image position (x, y) in pixels, y down.
  Vec direction(double x, double y) const {
    const double sx = (2 * x / width_ - 1) * tan_x_;
    const double sy = (1 - 2 * y / height_) * tan_y_;
    return forward_ + right_ * sx + up_ * sy;
  }

  // Image position of p; false behind the camera or outside the frame.
  bool project(const Vec& p, double* x, double* y) const {
    const Vec d = p - origin_;
    const double z = dot(d, forward_);
    if (!(z > 0)) return false;
    *x = (dot(d, right_) / z / tan_x_ + 1) * 0.5 * width_;
    *y = (1 - dot(d, up_) / z / tan_y_) * 0.5 * height_;
    return *x >= 0 && *x < width_ && *y >= 0 && *y < height_;
  }

  // Solid angle of the pixel seen along unit-free direction d from the pinhole.
  double pixel_solid_angle(const Vec& d) const {
    const double cos_theta = dot(normalize(d), forward_);
    const double area = (2 * tan_x_ / width_) * (2 * tan_y_ / height_);
    return area * cos_theta * cos_theta * cos_theta;
  }

 private:
  Vec origin_, forward_, right_, up_;
  int width_, height_;
  double tan_x_, tan_y_;
};

}  // namespace specpoly::render
