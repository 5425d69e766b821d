#include "vrf/render/render_margins.h"

#include "vrf/core/tolerances.h"

namespace vrf::render {

distributed::DomainMargins renderMargins(double step, double maxCellDiagonal, const Bounds3f& meshBounds) {
  // A little over, plus a rounding allowance relative to the mesh size: the boxes are float
  // (core/tolerances.h).
  const Vec3f extent = meshBounds.upper - meshBounds.lower;
  const double core = kMarginOverstep * step + kCoreMarginRoundingAllowance * static_cast<double>(extent.maxCoeff());
  return {core, core + kMarginOverstep * maxCellDiagonal};
}

distributed::MarginRule renderMarginRule(double sceneStep) {
  return [sceneStep](const distributed::WholeMeshFacts& facts) {
    return renderMargins(sceneStep > 0.0 ? sceneStep : facts.defaultStep, facts.maxCellDiagonal, facts.bounds);
  };
}

}  // namespace vrf::render
