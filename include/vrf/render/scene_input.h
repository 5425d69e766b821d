#pragma once
/// \file Where a scene's data comes from: the generator options of a built-in input, and input
/// file paths resolved against the scene file's directory. Shared by the one-process loader and
/// the distributed one, so both read exactly the same data.

#include <filesystem>
#include <string>

#include "vrf/gen/generator.h"
#include "vrf/render/scene.h"

namespace vrf::render {

/// The generator options the scene's `input` asks for (input.generator must be set).
gen::GenerateOptions generatorOptions(const InputDesc& input);

/// `file` as given when absolute, else relative to `base` (the scene file's directory).
std::filesystem::path resolveInputPath(const std::filesystem::path& base, const std::string& file);

}  // namespace vrf::render
