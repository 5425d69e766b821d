#pragma once
/// \file A scene whose input is one file that stores several time steps (an EnSight Gold case
/// with a time set, an Exodus II file, a CGNS file with BaseIterativeData) renders as a timestep
/// sequence, as a time series does (series_input.h): one frame per stored step, in time order
/// (steps of equal time keep their order), `out_0000.exr`, ... with the step's time in the EXR
/// header. A file with one step renders one frame, as before.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <vector>

#include "vrf/render/scene.h"

namespace vrf::render {

struct StoredStepsInput {
  std::filesystem::path file;       ///< input.file, resolved against the scene's folder.
  std::vector<std::size_t> steps;   ///< The stored step (0-based) of each frame, in time order.
  std::vector<double> times;        ///< The time of each frame.
  /// Only an EnSight case whose geometry file follows a time set may change its mesh between
  /// steps; Exodus II coordinates are fixed and vrf's CGNS reader reads one GridCoordinates.
  bool meshMayChange = false;
};

/// When `scene.input.file` is an EnSight .case, an Exodus II or a CGNS file storing two or more
/// time steps (io::meshTimeValues): those steps. Otherwise (a generator, another format, one
/// step) nullopt. InputError for a bad file (the reader's message), and for such a file combined
/// with `input.timesteps` or an orbit.
std::optional<StoredStepsInput> findStoredSteps(const SceneDesc& scene, const std::filesystem::path& sceneDirectory);

/// The pre-flight of a stored-step sequence, before its first frame renders: every file of every
/// step the run renders (`frames`, indices into input.steps) exists and is a readable regular
/// file, and for a C Binary EnSight case whose geometry does not change, each variable's file
/// of every step is as long as that of the sequence's first step (the same parts and values:
/// a shorter one is truncated). One Exodus II or CGNS file is checked when it is listed (a
/// truncated classic netCDF file by its declared size). InputError "<case>: step N (time T):
/// ..." otherwise.
void checkStoredSteps(const StoredStepsInput& input, const std::vector<int>& frames);

}  // namespace vrf::render
