#pragma once
/// \file The global sample lattice of a ray, t_k = (k + o)·Δs with an offset o in [0, 1) that
/// depends only on the ray's pixel (docs/model.md §3.3). A sample's t depends only on k, Δs and
/// the pixel, never on the cell, tile, thread or rank that evaluates it, so none of those can
/// introduce seams.

#include <cmath>
#include <cstdint>

namespace vrf::render {

/// The lattice offset of the fixed lattice t_k = (k + 1/2)·Δs (scene `sampling.lattice`:
/// `"fixed"`).
inline constexpr double kCentredLatticeOffset = 0.5;

/// The lattice offset of pixel (x, y) for `sampling.lattice` `"per-pixel"`: a hash of the pixel
/// index mapped to [0, 1). With one offset for every ray, the lattice points of neighbouring
/// rays lie on the same spheres (perspective) or planes (orthographic) around the eye, and where
/// they cut a layer thinner than Δs, the count of samples inside it jumps between neighbouring
/// pixels along contours: wood-grain rings. With an independent offset per pixel each ray's
/// samples are a stratified estimate of its integral (unbiased over the offset), so the rings
/// become fine noise that falls with the step. A hash of the pixel alone: every rank, tile and
/// thread count gives each ray the same offset.
inline double pixelLatticeOffset(int x, int y) {
  // splitmix64's finaliser over the pixel index: every output bit depends on every input bit.
  std::uint64_t h = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(y)) << 32) |
                    static_cast<std::uint32_t>(x);
  h += 0x9e3779b97f4a7c15ULL;
  h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ULL;
  h = (h ^ (h >> 27)) * 0x94d049bb133111ebULL;
  h ^= h >> 31;
  return static_cast<double>(h >> 11) * 0x1.0p-53;  // the top 53 bits: exactly representable, < 1
}

/// The lattice t_k = (k + offset)·step. Indices are whole numbers held in a double (exact up to
/// 2^53), so a ray of any length indexes its samples without overflow.
class SampleLattice {
 public:
  explicit SampleLattice(double step, double offset = kCentredLatticeOffset)
      : step_(step), inverseStep_(1.0 / step), offset_(offset) {}

  double step() const { return step_; }
  double offset() const { return offset_; }

  /// t_k.
  double point(double k) const { return (k + offset_) * step_; }

  /// The index of the first lattice point at or after t: the k with t_{k-1} < t <= t_k,
  /// exactly (the rounded guess is corrected by comparing the lattice points themselves).
  double firstAtOrAfter(double t) const {
    double k = std::ceil(t * inverseStep_ - offset_);
    while ((k + offset_) * step_ < t) k += 1.0;
    while ((k - 1.0 + offset_) * step_ >= t) k -= 1.0;
    return k;
  }

  /// Calls visit(t_k) for the lattice points in [tBegin, tEnd), in order, from index `first`
  /// (firstAtOrAfter(tBegin)); stops early and returns false as soon as visit returns false.
  template <class Visit>
  bool forEach(double first, double tEnd, Visit&& visit) const {
    double next = first;
    return forEach(first, tEnd, visit, next);
  }

  /// forEach that also leaves in `next`, when it returns true, the index of the first lattice
  /// point at or after tEnd: exactly firstAtOrAfter(tEnd), because the loop stops at the first k
  /// with t_k >= tEnd and t_{k-1} < tEnd holds (visited, or below tBegin <= tEnd). The next cell of
  /// a connected stretch starts at tEnd, so it takes its first index from here without the
  /// rounding and the two corrections of firstAtOrAfter.
  template <class Visit>
  bool forEach(double first, double tEnd, Visit&& visit, double& next) const {
    double k = first;
    for (; (k + offset_) * step_ < tEnd; k += 1.0)
      if (!visit((k + offset_) * step_)) return false;
    next = k;
    return true;
  }

 private:
  double step_;
  double inverseStep_;
  double offset_;
};

}  // namespace vrf::render
