#include "vrf/render/render_margins.h"

#include "vrf/core/error.h"
#include "vrf/core/tolerances.h"
#include "vrf/render/scene_arrays.h"

namespace vrf::render {

distributed::DomainMargins renderMargins(double step, double maxCellDiagonal, const Bounds3f& meshBounds,
                                         int cellRings) {
  // A little over, plus a rounding allowance relative to the mesh size: the boxes are float
  // (core/tolerances.h).
  const Vec3f extent = meshBounds.upper - meshBounds.lower;
  const double core = kMarginOverstep * step + kCoreMarginRoundingAllowance * static_cast<double>(extent.maxCoeff());
  return {core, core + kMarginOverstep * maxCellDiagonal * static_cast<double>(cellRings), {}};
}

distributed::MarginRule renderMarginRule(double sceneStep) {
  return [sceneStep](const distributed::WholeMeshFacts& facts) {
    return renderMargins(sceneStep > 0.0 ? sceneStep : facts.defaultStep, facts.maxCellDiagonal, facts.bounds);
  };
}

distributed::MarginRule renderMarginRule(const SceneDesc& scene) {
  return [&scene](const distributed::WholeMeshFacts& facts) {
    bool secondRing = false;
    std::vector<std::string> cellArrays;
    try {
      for (const SceneArray& array : sceneArrays(facts.pointArrays, facts.cellArrays, scene, "mesh"))
        if (array.association == field::Association::Cell) {
          cellArrays.push_back(array.name);
          secondRing = secondRing || array.differentiated;
        }
    } catch (const InputError&) {
      // No usable array: preparing the field fails with this message after the load, agreed on
      // by all ranks (render/prepared_field.h); the load itself needs no cell arrays then.
    }
    const double step = scene.sampling.step > 0.0 ? scene.sampling.step : facts.defaultStep;
    distributed::DomainMargins margins = renderMargins(step, facts.maxCellDiagonal, facts.bounds, secondRing ? 2 : 1);
    margins.cellArrays = std::move(cellArrays);
    return margins;
  };
}

}  // namespace vrf::render
