#pragma once
/// \file Image comparison for `vrf compare`: bringing two images (EXR, PNG, PPM) into one
/// comparison space, then RMSE, PSNR, SSIM, max difference, a count of differing pixels and a
/// heat map of the differences.
///
/// SSIM follows Wang, Bovik, Sheikh & Simoncelli (2004): luminance Y = 0.2126 R + 0.7152 G +
/// 0.0722 B of the comparison-space values, an 11 x 11 Gaussian window with sigma 1.5 (normalised
/// to sum 1), K1 = 0.01, K2 = 0.03, L = 1, averaged over every window position that lies wholly
/// inside the image ("valid" filtering). Images narrower or lower than 11 pixels use the largest
/// odd window that fits, with the same sigma.

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "vrf/image/image.h"
#include "vrf/image/preview.h"

namespace vrf::image {

/// How the samples of an image as read are stored.
enum class SampleEncoding {
  LinearPremultiplied,  ///< EXR, float TIFF: linear light, colour premultiplied by alpha.
  DisplayStraight,      ///< PNG, PPM, 8/16-bit TIFF: sRGB-encoded codes / max, straight (unassociated) alpha.
};

/// The space both images are compared in.
enum class CompareSpace {
  Display,  ///< sRGB-encoded colour in [0, 1] (EXR values are clamped, then encoded); the default.
  Linear,   ///< Linear light (PNG/PPM codes are decoded with the exact inverse sRGB curve).
};

/// What happens to alpha. Premultiplying and un-premultiplying are done in linear light.
enum class AlphaMode {
  Premultiplied,   ///< Compare premultiplied R, G, B and A (missing alpha = 1).
  Straight,        ///< Compare un-premultiplied R, G, B (0 where A = 0) and A.
  Ignore,          ///< Compare the stored R, G, B as they are; drop A.
  CompositeBlack,  ///< Compare R, G, B composited over black (= premultiplied colour); drop A.
};

/// The encoding of the image file at `path`, from its first bytes: EXR and 32-bit float TIFF are
/// LinearPremultiplied, anything else (PNG, PPM, 8/16-bit TIFF) DisplayStraight. InputError when the file cannot be opened.
SampleEncoding fileSampleEncoding(const std::filesystem::path& path);

/// The exact inverse of linearToSrgb on [0, 1] (input clamped; NaN -> 0).
double srgbToLinear(double encoded);

/// Channels R, G, B (and A for Premultiplied / Straight) of `image` in `space` with `alpha`
/// applied. A missing A counts as 1; missing R, G or B is an InputError naming `source`.
/// Non-finite samples become 0 and are counted in `nonFinite` (if not null).
Image prepareForComparison(const Image& image, SampleEncoding encoding, CompareSpace space,
                           AlphaMode alpha, const std::string& source, std::size_t* nonFinite = nullptr);

/// A pixel rectangle: left column, top row, width, height.
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
};

/// The pixels of `rect` (InputError naming `source` unless it lies inside the image and is not empty).
Image cropImage(const Image& image, const PixelRect& rect, const std::string& source);

/// `image` resampled bilinearly to width x height (pixel centres aligned, edges clamped).
Image resizeBilinear(const Image& image, int width, int height);

/// What compareImages measures. Differences are a - b over every channel the images share.
struct CompareMetrics {
  int width = 0;
  int height = 0;
  std::vector<std::string> channels;  ///< The compared channels, in a's order.
  double mse = 0.0;                   ///< Mean over pixels and channels of (a - b)^2.
  double rmse = 0.0;                  ///< sqrt(mse).
  double psnr = 0.0;                  ///< 10 log10(1 / mse) dB (peak 1); +inf when mse = 0.
  double ssim = 1.0;                  ///< Mean SSIM of the luminance (see the file comment).
  int ssimWindow = 11;                ///< The SSIM window side actually used.
  double maxAbsDifference = 0.0;      ///< Largest |a - b|.
  double pixelThreshold = 0.0;        ///< The threshold pixelsOverThreshold used.
  std::size_t pixelsOverThreshold = 0;  ///< Pixels whose largest channel |a - b| exceeds pixelThreshold.
};

/// Compares two images of the same size with the same channel names (InternalError otherwise:
/// callers prepare both sides alike). SSIM needs R, G and B; it is 1 when they are absent.
CompareMetrics compareImages(const Image& a, const Image& b, double pixelThreshold = 1.0 / 255.0);

/// Mean SSIM of the luminance of two same-size RGB images; `window` (if not null) receives the
/// window side used.
double ssimLuminance(const Image& a, const Image& b, int* window = nullptr);

/// The perceptual (viridis-like) colour ramp as sRGB-encoded RGB in [0, 1] for t in [0, 1]
/// (clamped; NaN -> 0): dark violet at 0 through blue and green to yellow at 1.
std::array<double, 3> heatRamp(double t);

/// An 8-bit RGB heat map: per pixel the largest channel |a - b| divided by `scale` (scale <= 0:
/// the largest difference in the image, so the worst pixel is yellow) mapped through heatRamp.
EncodedPreview differenceHeatMap(const Image& a, const Image& b, double scale = 0.0);

}  // namespace vrf::image
