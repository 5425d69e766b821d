#pragma once
// Figures of an image against a converged reference that the quality tests bound: PSNR and the
// largest difference (image/image_compare.h), the structure of the difference (rings, contours),
// and isolated dark pixels (speckles). All on the linear, premultiplied R, G, B a render stores.
#include <cstddef>

#include "vrf/image/image.h"

namespace vrf::test {

/// 10 log10(1 / MSE) over R, G, B of a - b (peak 1), in dB; +inf for identical images.
double psnrRgb(const image::Image& a, const image::Image& b);

/// The largest |a - b| over R, G, B.
double maxAbsRgb(const image::Image& a, const image::Image& b);

/// RMS over interior pixels and R, G, B of the 5-point Laplacian of the difference a - b: the
/// energy of the difference's top octave. A smooth bias (a slightly brighter band) has almost
/// none; contours (the wood-grain rings of a fixed sample lattice cutting thin layers) and
/// isolated outliers have much.
double laplacianEnergy(const image::Image& a, const image::Image& b);

/// RMS over R, G, B of the difference a - b averaged over (2 radius + 1)^2 boxes (only boxes
/// wholly inside the image): the error that is coherent over a few pixels. Rings are (their bands
/// are wider than a pixel); per-pixel noise of standard deviation s falls to s / (2 radius + 1).
double coherentError(const image::Image& a, const image::Image& b, int radius);

/// How much the difference a - b is structured rather than noise: per window of window x window
/// pixels, the largest |normalised autocorrelation| of the luminance difference at the lags
/// (1, 0), (0, 1), (1, 1), (1, -1), averaged over windows weighted by their energy. In [0, 1]:
/// contours (rings of period ~2 px, correlated along the contour, anti-correlated across) give
/// close to 1; independent per-pixel noise gives about 2 / window. Unlike the Laplacian energy,
/// this tells the rings of a fixed lattice from the equally strong but unstructured noise that
/// a per-pixel lattice offset turns them into.
double errorCorrelation(const image::Image& a, const image::Image& b, int window);

/// Pixels whose luminance is below `fraction` of the smallest luminance of their 8 neighbours,
/// where that smallest luminance is at least `floor`: dark dots inside bright bands, which a
/// smooth picture (however it varies) does not have.
std::size_t countDarkSpeckles(const image::Image& image, double fraction, double floor);

/// Pixels where the reference is covered (alpha above `covered`) but `image` has under a tenth
/// of the reference's alpha: rays that lost the mesh (a stretch with no sample, a walk that ended
/// early), the darkest kind of speckle.
std::size_t countLostPixels(const image::Image& image, const image::Image& reference, double covered);

}  // namespace vrf::test
