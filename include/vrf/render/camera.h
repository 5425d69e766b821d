#pragma once
/// \file Cameras in ParaView's terms (position, focal point, view up, vertical view angle in
/// degrees, parallel scale = half the view height in world units for orthographic projection).
///
/// Rays carry a unit direction and t measured from the camera: from the eye for perspective,
/// from the plane through `position` perpendicular to the view direction for orthographic.
/// t = 0 is therefore fixed by the camera alone, which is what puts every sample of a ray on one
/// global lattice t_k = (k + o)·Δs (o from the pixel alone, sample_lattice.h), whatever cell,
/// tile or rank evaluates it.

#include <string>

#include "vrf/core/types.h"

namespace vrf::render {

enum class Projection { Perspective, Orthographic };

/// What a scene file says about the camera.
struct CameraDesc {
  Vec3d position{0.0, -1.0, 0.0};
  Vec3d focalPoint{0.0, 0.0, 0.0};
  Vec3d viewUp{0.0, 0.0, 1.0};
  double viewAngle = 30.0;     ///< Vertical field of view in degrees (perspective).
  double parallelScale = 1.0;  ///< Half the view height in world units (orthographic).
  Projection projection = Projection::Perspective;
};

/// A primary ray: origin, unit direction and the t at which the lattice starts (always 0 here).
struct CameraRay {
  Vec3d origin;
  Vec3d direction;
};

/// The camera frame derived once from a CameraDesc for an image size.
class Camera {
 public:
  /// Throws InputError (source "camera") for a zero view direction, a view-up parallel to it,
  /// a view angle outside (0, 180) or a non-positive parallel scale.
  Camera(const CameraDesc& desc, int width, int height);

  /// The ray through pixel (px, py), 0 <= px < width, 0 <= py < height, (0,0) = top-left
  /// corner of the image; (px + 0.5, py + 0.5) is the pixel centre.
  CameraRay ray(double px, double py) const;

  const CameraDesc& desc() const { return desc_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const Vec3d& forward() const { return forward_; }
  const Vec3d& right() const { return right_; }
  const Vec3d& up() const { return up_; }

 private:
  CameraDesc desc_;
  int width_, height_;
  Vec3d forward_, right_, up_;
  double halfHeight_;  ///< Perspective: tan(angle/2); orthographic: parallel scale.
  double aspect_;
};

/// A camera that frames `bounds` the way ParaView's "reset camera" does: looking at the centre
/// along `viewDirection` with `viewUp`, far enough that the bounding sphere fits the view angle.
CameraDesc frameBounds(const Bounds3f& bounds, const Vec3d& viewDirection, const Vec3d& viewUp,
                       double viewAngle, Projection projection);

/// The camera moved `angleDegrees` about the axis through the focal point along view-up
/// (an orbit step).
CameraDesc orbit(const CameraDesc& desc, double angleDegrees);

}  // namespace vrf::render
