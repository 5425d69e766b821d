#pragma once
/// \file The global sample lattice of a ray, t_k = (k + 1/2)·Δs (docs/model.md §3.3). A sample's
/// t depends only on k and Δs, never on the cell, tile, thread or rank that evaluates it, so
/// none of those can introduce seams.

#include <cmath>

namespace vrf::render {

/// The lattice t_k = (k + 1/2)·step. Indices are whole numbers held in a double (exact up to
/// 2^53), so a ray of any length indexes its samples without overflow.
class SampleLattice {
 public:
  explicit SampleLattice(double step) : step_(step), inverseStep_(1.0 / step) {}

  double step() const { return step_; }

  /// t_k.
  double point(double k) const { return (k + 0.5) * step_; }

  /// The index of the first lattice point at or after t: the k with t_{k-1} < t <= t_k,
  /// exactly (the rounded guess is corrected by comparing the lattice points themselves).
  double firstAtOrAfter(double t) const {
    double k = std::ceil(t * inverseStep_ - 0.5);
    while ((k + 0.5) * step_ < t) k += 1.0;
    while ((k - 0.5) * step_ >= t) k -= 1.0;
    return k;
  }

  /// Calls visit(t_k) for the lattice points in [tBegin, tEnd), in order, from index `first`
  /// (firstAtOrAfter(tBegin)); stops early and returns false as soon as visit returns false.
  template <class Visit>
  bool forEach(double first, double tEnd, Visit&& visit) const {
    for (double k = first; (k + 0.5) * step_ < tEnd; k += 1.0)
      if (!visit((k + 0.5) * step_)) return false;
    return true;
  }

 private:
  double step_;
  double inverseStep_;
};

}  // namespace vrf::render
