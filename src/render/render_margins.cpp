#include "vrf/render/render_margins.h"

namespace vrf::render {

distributed::DomainMargins renderMargins(double step, double maxCellDiagonal, const Bounds3f& meshBounds) {
  // 1 % over, plus a rounding allowance relative to the mesh size: the boxes are float.
  const Vec3f extent = meshBounds.upper - meshBounds.lower;
  const double core = 1.01 * step + 1e-5 * static_cast<double>(extent.maxCoeff());
  return {core, core + 1.01 * maxCellDiagonal};
}

distributed::MarginRule renderMarginRule(double sceneStep) {
  return [sceneStep](const distributed::WholeMeshFacts& facts) {
    return renderMargins(sceneStep > 0.0 ? sceneStep : facts.defaultStep, facts.maxCellDiagonal, facts.bounds);
  };
}

}  // namespace vrf::render
