#pragma once
/// \file The preview's automatic exposure: the rule that makes a default render's PNG neither
/// washed out nor dark whatever the data's scale. The EXR stays linear; only the preview's
/// encoding (image/preview.h) is scaled by 2^exposure.
///
/// Rule: over the pixels the mesh covers (A > 0) take the luminance of the stored colour,
/// Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec. 709, linear, premultiplied as stored, so the
/// background and partial coverage count as the viewer sees them); the exposure puts its 99th
/// percentile (nearest rank) at linear Y = 0.8 (sRGB code 231 of 255): the brightest 1 % may clip,
/// the rest keeps its contrast below white. The percentile is a property of the pixel values
/// alone, so the exposure is the same for any thread or rank count given the same image.

#include <optional>

#include "vrf/image/image.h"

namespace vrf::image {

/// The percentile (in percent) of the covered pixels' luminance that the exposure places.
inline constexpr double kAutoExposurePercentile = 99.0;
/// The linear luminance that percentile is brought to.
inline constexpr double kAutoExposureLevel = 0.8;
/// The exposure is clamped to the range a scene's `image.exposure` may take.
inline constexpr double kMaxExposureStops = 30.0;

/// Rec. 709 luminance of linear R, G, B.
double luminance(double r, double g, double b);

/// The `percent` percentile by nearest rank (the ceil(percent/100 · n)-th smallest value) of the
/// luminance of the pixels with A > 0 and a finite luminance (all pixels when there is no A);
/// nullopt when there are none. InternalError if R, G or B is missing.
std::optional<double> coveredLuminancePercentile(const Image& image, double percent);

/// The exposure in stops the rule gives `image`: log2(kAutoExposureLevel / Y99), clamped to
/// ±kMaxExposureStops; 0 when no pixel is covered or Y99 is not positive (nothing to expose).
double automaticExposure(const Image& image);

}  // namespace vrf::image
