#include "vrf/core/scalar_type.h"

#include <array>
#include <utility>

namespace vrf {
namespace {

struct TypeInfo {
  ScalarType type;
  std::size_t size;
  std::string_view xml;
};

constexpr std::array<TypeInfo, 10> kTypes{{
    {ScalarType::Int8, 1, "Int8"},
    {ScalarType::UInt8, 1, "UInt8"},
    {ScalarType::Int16, 2, "Int16"},
    {ScalarType::UInt16, 2, "UInt16"},
    {ScalarType::Int32, 4, "Int32"},
    {ScalarType::UInt32, 4, "UInt32"},
    {ScalarType::Int64, 8, "Int64"},
    {ScalarType::UInt64, 8, "UInt64"},
    {ScalarType::Float32, 4, "Float32"},
    {ScalarType::Float64, 8, "Float64"},
}};

const TypeInfo& info(ScalarType type) { return kTypes[static_cast<std::size_t>(type)]; }

}  // namespace

std::size_t scalarSize(ScalarType type) { return info(type).size; }

bool isFloating(ScalarType type) { return type == ScalarType::Float32 || type == ScalarType::Float64; }

std::string_view xmlName(ScalarType type) { return info(type).xml; }

std::optional<ScalarType> parseXmlScalarType(std::string_view name) {
  for (const TypeInfo& t : kTypes)
    if (t.xml == name) return t.type;
  // Old VTK writers used the C names in XML files too.
  if (name == "Float") return ScalarType::Float32;
  if (name == "Double") return ScalarType::Float64;
  return std::nullopt;
}

std::optional<ScalarType> parseLegacyScalarType(std::string_view name) {
  static constexpr std::array<std::pair<std::string_view, ScalarType>, 18> kLegacy{{
      {"bit", ScalarType::UInt8},
      {"char", ScalarType::Int8},
      {"signed_char", ScalarType::Int8},
      {"unsigned_char", ScalarType::UInt8},
      {"short", ScalarType::Int16},
      {"unsigned_short", ScalarType::UInt16},
      {"int", ScalarType::Int32},
      {"unsigned_int", ScalarType::UInt32},
      {"long", ScalarType::Int64},
      {"unsigned_long", ScalarType::UInt64},
      {"vtktypeint64", ScalarType::Int64},
      {"vtktypeuint64", ScalarType::UInt64},
      {"vtkIdType", ScalarType::Int64},
      {"float", ScalarType::Float32},
      {"double", ScalarType::Float64},
      {"vtktypeint32", ScalarType::Int32},
      {"vtktypeuint32", ScalarType::UInt32},
      {"idtype", ScalarType::Int64},
  }};
  for (const auto& [legacy, type] : kLegacy)
    if (legacy == name) return type;
  return std::nullopt;
}

}  // namespace vrf
