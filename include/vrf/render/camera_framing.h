#pragma once
/// \file The automatic camera's framing: how far from the mesh bounds the camera stands
/// (perspective) or how large its parallel scale is (orthographic) so that the box fills a set
/// fraction of the image in its limiting dimension. ParaView's "reset camera" fits the bounding
/// sphere, which leaves a box seen side-on at well under half the image; this fits the points
/// the mesh lies within the convex hull of (render/framing_points.h), or the box's eight corners,
/// as the camera projects them.

#include <span>

#include "vrf/render/camera.h"

namespace vrf::render {

/// The fraction of the image half-width or half-height, from the image centre, that the farthest
/// projected corner of the bounds reaches in the limiting dimension: 0.9 leaves a 5 % margin on
/// each side of a symmetric view.
inline constexpr double kFramingFraction = 0.9;

/// What the framing needs besides the bounds.
struct FramingView {
  Vec3d viewDirection{0.0, 1.0, 0.0};  ///< From the camera toward the focal point (any length).
  Vec3d viewUp{0.0, 0.0, 1.0};
  double viewAngle = 30.0;  ///< Vertical, degrees (perspective).
  Projection projection = Projection::Perspective;
  double aspect = 1.0;      ///< Image width / height.
  double fraction = kFramingFraction;
  /// Orbit angles (degrees, about view-up through the focal point) the camera will also be
  /// turned to: the framing holds for every one of them. Empty: the given view only.
  std::span<const double> orbitDegrees;
  /// Points whose convex hull holds the mesh (framingPoints()); empty: the corners of the bounds.
  std::span<const Vec3d> hullPoints;
};

/// A camera looking along `view.viewDirection` at the centre of `bounds` with every projected
/// hull point (or corner) `view.fraction` of the image's half-extents from the centre, and one corner at
/// that fraction in the limiting dimension. Perspective: the distance is the smallest that
/// satisfies every corner (at least clear of the box); orthographic: the parallel scale, the
/// camera standing outside the bounding sphere. The parallel scale is set in both cases (what
/// an orthographic switch of the same view would need). Empty bounds: frameBounds' camera.
CameraDesc fitBounds(const Bounds3f& bounds, const FramingView& view);

}  // namespace vrf::render
