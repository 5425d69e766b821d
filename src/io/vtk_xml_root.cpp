#include "vtk_xml_root.h"

#include <algorithm>

#include "vrf/core/error.h"

namespace vrf::io::xml {

std::string lineOf(std::string_view bytes, std::ptrdiff_t offset) {
  if (offset < 0) return "";
  const auto end = std::min(static_cast<std::size_t>(offset), bytes.size());
  return "line " + std::to_string(std::count(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(end), '\n') + 1);
}

pugi::xml_node loadVtkXmlRoot(pugi::xml_document& document, std::string_view bytes, const std::string& source,
                              std::string_view type) {
  const pugi::xml_parse_result result = document.load_buffer(bytes.data(), bytes.size());
  if (!result) throwInputError(source, lineOf(bytes, result.offset), std::string("XML error: ") + result.description());
  const pugi::xml_node root = document.child("VTKFile");
  if (!root) throwInputError(source, "", "no <VTKFile> root element (not a VTK XML file)");
  const std::string_view given = root.attribute("type").value();
  if (given != type)
    throwInputError(source, "VTKFile (" + lineOf(bytes, root.offset_debug()) + ")",
                    "type '" + std::string(given) + "' is not " + std::string(type));
  const std::string element(type);
  const pugi::xml_node node = root.child(element.c_str());
  if (!node) throwInputError(source, "VTKFile", "no <" + element + "> element");
  return node;
}

}  // namespace vrf::io::xml
