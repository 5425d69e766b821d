#pragma once
/// \file Flake optics of one sample from its orientation state: extinction from the flakes'
/// facing of the eye, colour from the light (docs/model.md §3.3), or the 2012 paper's per-sample
/// opacity.

#include <algorithm>

#include "vrf/core/types.h"
#include "vrf/orientation/orientation_state.h"
#include "vrf/render/render_parameters.h"
#include "vrf/render/sample_optics.h"

namespace vrf::render {

/// The shading of one ray: its view, light and half directions are fixed once per ray.
class SampleShader {
 public:
  /// `rayDirection`: the camera ray's direction (away from the eye).
  SampleShader(const RenderParameters& parameters, const Vec3d& rayDirection)
      : p_(parameters),
        headlight_(parameters.light == LightKind::Headlight),
        v_(-rayDirection),
        l_(headlight_ ? v_ : parameters.lightDirection),
        // With a headlight the light and the half vector are the view direction itself: shade()
        // then evaluates the view's response once for extinction and diffuse light.
        h_(headlight_ ? v_ : orientation::referenceDirection(orientation::ReferenceDirection::Half, l_, v_)),
        glossyDirection_(parameters.model == VisualModel::Eigen &&
                                 parameters.eigenDirection == orientation::ReferenceDirection::Light
                             ? l_
                             : h_),
        viewFloat_(v_.cast<float>()),
        lightFloat_(l_.cast<float>()),
        glossyFloat_(glossyDirection_.cast<float>()),
        ambientColor_(parameters.albedo * parameters.ambient),
        tint_(parameters.albedo * parameters.lightIntensity) {}

  /// shade(OrientationState::oriented(normal, confidence)) for a unit normal in float, as the
  /// tensor method's float path gives it: the normal's facings are formed in float (the normal
  /// carries no more), the rest as shade() does, without building the state.
  SampleOptics shadeOriented(const Vec3f& normal, double confidence) const {
    if (p_.preset == Preset::Paper2012)
      return shade(orientation::OrientationState::oriented(normal.cast<double>(), confidence));
    const double iso = 1.0 - confidence;
    const double facingView = confidence * std::abs(static_cast<double>(normal.dot(viewFloat_))) + iso * 0.5;
    SampleOptics o;
    o.sigma = p_.sigma0 * facingView;
    const double diffuse =
        p_.diffuse *
        (headlight_ ? facingView : confidence * std::abs(static_cast<double>(normal.dot(lightFloat_))) + iso * 0.5);
    double glossy = iso * p_.lobe.isoValue;
    if (confidence != 0.0)
      glossy += confidence * orientation::lobePower(std::abs(static_cast<double>(normal.dot(glossyFloat_))), p_.lobe);
    o.color = ambientColor_ + tint_ * (diffuse + p_.specular * glossy);
    return o;
  }

  SampleOptics shade(const orientation::OrientationState& s) const {
    SampleOptics o;
    const Vec3d tint = p_.albedo * p_.lightIntensity;
    if (p_.preset == Preset::Paper2012) {
      // Navratil et al. 2012: opacity = |n.v| per sample (eigen: from the light direction and
      // I_rot when tumbling), lit by the flake intensity. Per sample, so step-dependent by design.
      const double facing =
          p_.model == VisualModel::Eigen ? orientation::response(s, l_) : orientation::response(s, v_);
      o.paperAlpha = std::clamp(facing * p_.sigma0 * p_.step, 0.0, 1.0);
      const double intensity =
          p_.model == VisualModel::Eigen
              ? orientation::flakeIntensity(s, l_, v_, p_.eigenDirection)
              : p_.diffuse * orientation::response(s, l_) + p_.specular * orientation::glossyResponse(s, h_, p_.lobe);
      o.color = p_.albedo * p_.ambient + tint * intensity;
      return o;
    }
    const double facingView = orientation::response(s, v_);
    o.sigma = p_.sigma0 * facingView;
    const double diffuse = p_.diffuse * (headlight_ ? facingView : orientation::response(s, l_));
    const double specular = p_.specular * orientation::glossyResponse(s, glossyDirection_, p_.lobe);
    o.color = p_.albedo * p_.ambient + tint * (diffuse + specular);
    return o;
  }

 private:
  const RenderParameters& p_;
  bool headlight_;
  Vec3d v_;  ///< Toward the eye.
  Vec3d l_;  ///< Toward the light.
  Vec3d h_;  ///< Half vector of l and v.
  Vec3d glossyDirection_;
  Vec3f viewFloat_, lightFloat_, glossyFloat_;  ///< The same directions in float, for shadeOriented.
  Vec3d ambientColor_, tint_;
};

}  // namespace vrf::render
