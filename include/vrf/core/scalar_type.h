#pragma once
/// \file The element types that VTK files store, with their VTK spellings.

#include <cstddef>
#include <optional>
#include <string_view>

namespace vrf {

/// Element type of an array on disk.
enum class ScalarType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64 };

/// Bytes per element.
std::size_t scalarSize(ScalarType type);

/// True for Float32 and Float64.
bool isFloating(ScalarType type);

/// The VTK XML spelling ("Float32", "Int64", ...).
std::string_view xmlName(ScalarType type);

/// Parses a VTK XML type name ("Float32", "UInt8", ...); nullopt if unknown.
std::optional<ScalarType> parseXmlScalarType(std::string_view name);

/// Parses a VTK legacy type name ("float", "double", "int", "vtktypeint64", ...); nullopt if unknown.
std::optional<ScalarType> parseLegacyScalarType(std::string_view name);

}  // namespace vrf
