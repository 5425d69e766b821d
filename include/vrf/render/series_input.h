#pragma once
/// \file A scene whose input is a time series (`.pvd`, `.vtk.series`, `.vtu.series`,
/// `.vtm.series`; io/time_series.h) renders as a timestep sequence: its files in time order,
/// one frame each, the traversal kept while the mesh does not change.

#include <filesystem>
#include <optional>
#include <vector>

#include "vrf/render/scene.h"

namespace vrf::render {

struct SeriesInput {
  std::filesystem::path collection;  ///< The .pvd or .series file, resolved against the scene's folder.
  std::vector<double> times;         ///< The time of each frame: input.file's, then each timestep's.
};

/// When `scene.input.file` names a time series: reads it (every entry checked to be a readable
/// regular file, io::readTimeSeries), makes its first entry `input.file` and the others
/// `input.timesteps`, in time order (paths that resolve against `sceneDirectory` as the
/// collection's own names resolve against its folder), and returns the collection and the
/// times. Otherwise nullopt, the scene untouched. InputError for a time series combined with
/// `input.timesteps` (the collection lists them) or an orbit.
std::optional<SeriesInput> expandTimeSeries(SceneDesc& scene, const std::filesystem::path& sceneDirectory);

}  // namespace vrf::render
