#include "vrf/render/series_input.h"

#include "vrf/core/error.h"
#include "vrf/io/time_series.h"
#include "vrf/render/scene_input.h"

namespace vrf::render {

std::optional<SeriesInput> expandTimeSeries(SceneDesc& scene, const std::filesystem::path& sceneDirectory) {
  if (!scene.input.generator.empty() || !io::isTimeSeriesPath(scene.input.file)) return std::nullopt;
  if (!scene.input.timesteps.empty())
    throwInputError("scene", "input.timesteps",
                    "cannot be combined with a time series input (" + scene.input.file + " lists the timesteps)");
  if (scene.frames.orbitFrames > 1)
    throwInputError("scene", "frames.orbit", "an orbit and a time series cannot be combined");
  SeriesInput series;
  series.collection = resolveInputPath(sceneDirectory, scene.input.file);
  const std::vector<io::TimeSeriesEntry> entries = io::readTimeSeries(series.collection);
  // The collection's names are relative to its folder; joined to the folder of input.file as the
  // scene gave it, they resolve against the scene's folder (resolveInputPath) to the same files.
  const std::filesystem::path folder = std::filesystem::path(scene.input.file).parent_path();
  for (std::size_t i = 0; i < entries.size(); ++i) {
    std::string file = (folder / std::filesystem::path(entries[i].name)).lexically_normal().string();
    if (i == 0) {
      scene.input.file = std::move(file);
    } else {
      scene.input.timesteps.push_back(std::move(file));
    }
    series.times.push_back(entries[i].time);
  }
  return series;
}

}  // namespace vrf::render
