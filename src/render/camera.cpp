#include "vrf/render/camera.h"

#include <cmath>
#include <numbers>

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

}  // namespace

Camera::Camera(const CameraDesc& desc, int width, int height)
    : desc_(desc), width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throwInputError("camera", "image size", "width and height must be positive");
  const Vec3d view = desc.focalPoint - desc.position;
  if (!(view.norm() > 0.0) || !view.allFinite())
    throwInputError("camera", "camera.focal_point", "must differ from camera.position");
  forward_ = view.normalized();
  const Vec3d side = forward_.cross(desc.viewUp);
  if (!(side.norm() > 1e-9 * desc.viewUp.norm()))
    throwInputError("camera", "camera.view_up", "must not be parallel to the view direction");
  right_ = side.normalized();
  up_ = right_.cross(forward_);
  aspect_ = static_cast<double>(width) / static_cast<double>(height);
  if (desc.projection == Projection::Perspective) {
    if (!(desc.viewAngle > 0.0 && desc.viewAngle < 180.0))
      throwInputError("camera", "camera.view_angle", "must be in (0, 180) degrees");
    halfHeight_ = std::tan(radians(desc.viewAngle) / 2.0);
  } else {
    if (!(desc.parallelScale > 0.0))
      throwInputError("camera", "camera.parallel_scale", "must be positive");
    halfHeight_ = desc.parallelScale;
  }
}

CameraRay Camera::ray(double px, double py) const {
  // Screen coordinates in [-1, 1], y up.
  const double sx = 2.0 * px / width_ - 1.0;
  const double sy = 1.0 - 2.0 * py / height_;
  const Vec3d offset = (sx * aspect_ * halfHeight_) * right_ + (sy * halfHeight_) * up_;
  if (desc_.projection == Projection::Perspective)
    return {desc_.position, (forward_ + offset).normalized()};
  return {desc_.position + offset, forward_};
}

CameraDesc frameBounds(const Bounds3f& bounds, const Vec3d& viewDirection, const Vec3d& viewUp,
                       double viewAngle, Projection projection) {
  CameraDesc desc;
  const Vec3d lower = bounds.lower.cast<double>(), upper = bounds.upper.cast<double>();
  const Vec3d centre = 0.5 * (lower + upper);
  const double radius = std::max(0.5 * (upper - lower).norm(), 1e-30);
  desc.focalPoint = centre;
  desc.viewUp = viewUp;
  desc.viewAngle = viewAngle;
  desc.projection = projection;
  desc.parallelScale = radius;
  const double distance = radius / std::sin(radians(viewAngle) / 2.0);
  desc.position = centre - distance * viewDirection.normalized();
  return desc;
}

CameraDesc orbit(const CameraDesc& desc, double angleDegrees) {
  const Eigen::AngleAxisd rotation(radians(angleDegrees), desc.viewUp.normalized());
  CameraDesc out = desc;
  out.position = desc.focalPoint + rotation * (desc.position - desc.focalPoint);
  return out;
}

}  // namespace vrf::render
