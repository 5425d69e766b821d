#include "vrf/render/camera_framing.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace vrf::render {
namespace {

double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

/// The corners of `bounds` relative to its centre.
std::array<Vec3d, 8> centredCorners(const Bounds3f& bounds, const Vec3d& centre) {
  std::array<Vec3d, 8> corners;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3d p((corner & 1) ? bounds.upper.x() : bounds.lower.x(), (corner & 2) ? bounds.upper.y() : bounds.lower.y(),
                  (corner & 4) ? bounds.upper.z() : bounds.lower.z());
    corners[static_cast<std::size_t>(corner)] = p - centre;
  }
  return corners;
}

}  // namespace

CameraDesc fitBounds(const Bounds3f& bounds, const FramingView& view) {
  if (bounds.empty()) return frameBounds(bounds, view.viewDirection, view.viewUp, view.viewAngle, view.projection);
  const Vec3d lower = bounds.lower.cast<double>(), upper = bounds.upper.cast<double>();
  const Vec3d centre = 0.5 * (lower + upper);
  const double radius = std::max(0.5 * (upper - lower).norm(), 1e-30);
  const Vec3d forward = view.viewDirection.normalized();
  const Vec3d right = forward.cross(view.viewUp).normalized(), up = right.cross(forward);
  const Vec3d axis = view.viewUp.normalized();
  const double tanHalf = std::tan(radians(view.viewAngle) / 2.0);
  const double fraction = view.fraction;

  // Turning the camera by +angle about view-up is turning the box by -angle in front of it.
  const double noOrbit[1] = {0.0};
  const std::span<const double> angles = view.orbitDegrees.empty() ? std::span<const double>(noOrbit) : view.orbitDegrees;
  double halfRight = 0.0, halfUp = 0.0;  // Orthographic: largest screen offsets.
  double distance = 0.0;                 // Perspective: smallest eye-to-centre distance that fits.
  double deepest = 0.0;                  // Largest corner offset toward the camera.
  for (const double angle : angles) {
    const Eigen::AngleAxisd turn(-radians(angle), axis);
    const auto fit = [&](const Vec3d& offset) {
      const Vec3d c = turn * offset;
      const double r = std::abs(c.dot(right)), u = std::abs(c.dot(up)), d = c.dot(forward);
      halfRight = std::max(halfRight, r);
      halfUp = std::max(halfUp, u);
      deepest = std::max(deepest, -d);
      // The corner projects to r / (distance + d) / (aspect tan) across and u / (distance + d) / tan
      // up; each must stay within the fraction.
      distance = std::max({distance, r / (fraction * view.aspect * tanHalf) - d, u / (fraction * tanHalf) - d});
    };
    if (view.hullPoints.empty()) {
      for (const Vec3d& corner : centredCorners(bounds, centre)) fit(corner);
    } else {
      for (const Vec3d& point : view.hullPoints) fit(point - centre);
    }
  }

  CameraDesc desc;
  desc.focalPoint = centre;
  desc.viewUp = view.viewUp;
  desc.viewAngle = view.viewAngle;
  desc.projection = view.projection;
  desc.parallelScale = std::max({halfUp, halfRight / view.aspect, 1e-30}) / fraction;
  if (view.projection == Projection::Perspective) {
    // A very wide angle could fit with the eye inside the box: keep every corner in front of it.
    distance = std::max(distance, deepest + 1e-3 * radius);
  } else {
    // Orthographic rays start on the plane through the position: stand outside the bounding sphere.
    distance = radius / std::sin(radians(view.viewAngle) / 2.0);
  }
  desc.position = centre - distance * forward;
  return desc;
}

}  // namespace vrf::render
