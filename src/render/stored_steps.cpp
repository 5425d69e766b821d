#include "vrf/render/stored_steps.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <numeric>
#include <string>

#include "vrf/core/error.h"
#include "vrf/io/ensight_case.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/render/scene_input.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

bool storesSteps(const fs::path& path) {
  return io::lowerExtension(path) == ".case" || io::isExodusPath(path) || io::isCgnsPath(path);
}

std::string timeText(double time) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, time).ptr;
  return std::string(text, end);
}

/// Whether the file starts with EnSight's "C Binary" record (any case, as the reader accepts it).
bool isCBinary(const fs::path& geometry) {
  std::ifstream in(geometry, std::ios::binary);
  char head[8] = {};
  if (!in.read(head, sizeof head)) return false;
  const std::string_view expected = "c binary";
  for (std::size_t i = 0; i < expected.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(head[i])) != expected[i]) return false;
  return true;
}

/// The collection rule (io::readTimeSeries): an existing, readable regular file.
void checkStepFile(const io::EnsightCase& ensight, const std::string& place, const fs::path& file) {
  const std::string source = ensight.path.string();
  const std::string name = "file '" + file.lexically_relative(ensight.path.parent_path()).string() + "': ";
  std::error_code error;
  if (!fs::exists(file, error)) throwInputError(source, place, name + "not found");
  if (!fs::is_regular_file(file, error))
    throwInputError(source, place, name + "not a regular file; inputs must be regular files");
  if (!std::ifstream(file, std::ios::binary)) throwInputError(source, place, name + "cannot be read");
}

void checkEnsightSteps(const StoredStepsInput& input, const std::vector<int>& frames) {
  const io::EnsightCase ensight = io::readEnsightCase(input.file);
  const std::uint64_t firstStep = input.steps[static_cast<std::size_t>(frames.front())];
  // With one geometry for all steps, a variable's C Binary file holds the same records of the
  // same parts at every step, so every step's file has the first one's length.
  const bool sameLayout = !input.meshMayChange && isCBinary(ensight.geometryPath(firstStep));
  std::vector<std::uintmax_t> firstSizes;
  for (const int frame : frames) {
    const std::uint64_t step = input.steps[static_cast<std::size_t>(frame)];
    const std::string place = "step " + std::to_string(step) + " (time " + timeText(input.times[static_cast<std::size_t>(frame)]) + ")";
    checkStepFile(ensight, place, ensight.geometryPath(step));
    for (std::size_t v = 0; v < ensight.variables.size(); ++v) {
      const fs::path file = ensight.variablePath(ensight.variables[v], step);
      checkStepFile(ensight, place, file);
      if (!sameLayout) continue;
      std::error_code error;
      const std::uintmax_t size = fs::file_size(file, error);
      if (error) continue;  // checked readable above; the reader reports what it finds
      if (firstSizes.size() <= v) {
        firstSizes.push_back(size);
      } else if (size != firstSizes[v]) {
        throwInputError(ensight.path.string(), place,
                        "file '" + file.lexically_relative(ensight.path.parent_path()).string() + "' has " +
                            std::to_string(size) + " bytes, that of step " + std::to_string(firstStep) + " " +
                            std::to_string(firstSizes[v]) + ": with one geometry every step's '" +
                            ensight.variables[v].name + "' file has the same length (truncated or corrupt)");
      }
    }
  }
}

}  // namespace

std::optional<StoredStepsInput> findStoredSteps(const SceneDesc& scene, const fs::path& sceneDirectory) {
  if (!scene.input.generator.empty() || scene.input.file.empty()) return std::nullopt;
  const fs::path file = resolveInputPath(sceneDirectory, scene.input.file);
  if (!storesSteps(file)) return std::nullopt;
  const std::vector<double> times = io::meshTimeValues(file);
  if (times.size() < 2) return std::nullopt;
  if (!scene.input.timesteps.empty())
    throwInputError("scene", "input.timesteps",
                    "cannot be combined with an input that stores time steps (" + scene.input.file + " has " +
                        std::to_string(times.size()) + ")");
  if (scene.frames.orbitFrames > 1)
    throwInputError("scene", "frames.orbit",
                    "an orbit and an input's time steps cannot be combined (" + scene.input.file + " has " +
                        std::to_string(times.size()) + ")");
  for (std::size_t step = 0; step < times.size(); ++step)
    if (!std::isfinite(times[step]))
      throwInputError(file.string(), "time steps", "step " + std::to_string(step) + " has the time " +
                                                       timeText(times[step]) + "; a sequence needs finite times");
  StoredStepsInput input;
  input.file = file;
  input.steps.resize(times.size());
  std::iota(input.steps.begin(), input.steps.end(), std::size_t{0});
  // Time order, as a collection's entries; writers store increasing times, and then this is step order.
  std::stable_sort(input.steps.begin(), input.steps.end(),
                   [&](std::size_t a, std::size_t b) { return times[a] < times[b]; });
  for (const std::size_t step : input.steps) input.times.push_back(times[step]);
  if (io::lowerExtension(file) == ".case") input.meshMayChange = io::readEnsightCase(file).geometryTimeSet != 0;
  return input;
}

void checkStoredSteps(const StoredStepsInput& input, const std::vector<int>& frames) {
  if (frames.empty() || io::lowerExtension(input.file) != ".case") return;
  checkEnsightSteps(input, frames);
}

}  // namespace vrf::render
