#include "vrf/render/scene_arrays.h"

#include "vrf/core/error.h"
#include "vrf/field/cell_to_point.h"

namespace vrf::render {

std::vector<SceneArray> sceneArrays(const mesh::FieldSet& pointData, const mesh::FieldSet& cellData,
                                    const SceneDesc& scene, const std::string& source) {
  const std::string& scalar = scene.transferFunction.array;
  if (scene.model == VisualModel::Scalar && !scalar.empty()) {
    if (pointData.find(scalar)) return {{scalar, field::Association::Point, false}};
    if (cellData.find(scalar)) return {{scalar, field::Association::Cell, false}};
    throwInputError(source, "transfer_function.array", "no point or cell array named '" + scalar + "'");
  }
  const field::VelocityArray velocity =
      field::resolveVelocityArray(pointData, cellData, scene.input.velocityArray, source);
  const bool differentiated = scene.model != VisualModel::Scalar && scene.input.gradientArray.empty();
  return {{velocity.name, velocity.association, differentiated}};
}

std::vector<std::string> convertSceneCellData(mesh::HexMesh& mesh, const SceneDesc& scene, const std::string& source) {
  std::vector<std::string> notes;
  for (const SceneArray& array : sceneArrays(mesh.pointData, mesh.cellData, scene, source))
    if (array.association == field::Association::Cell)
      if (std::optional<std::string> note = field::addPointDataFromCells(mesh, array.name, source))
        notes.push_back(std::move(*note));
  return notes;
}

}  // namespace vrf::render
