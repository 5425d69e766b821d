#pragma once
/// \file The first steps of every VTK XML list file (.pvtu, .pvd, .vtm): parse the document and
/// find the element of the expected type under <VTKFile>, with one-line errors naming the line.

#include <cstddef>
#include <pugixml.hpp>
#include <string>
#include <string_view>

namespace vrf::io::xml {

/// "line L" of byte `offset` in `bytes` (empty for a negative offset).
std::string lineOf(std::string_view bytes, std::ptrdiff_t offset);

/// Parses `bytes` into `document` and returns the <`type`> element under a <VTKFile
/// type="`type`"> root. InputError "<source>: <place>: ..." for invalid XML, another root, another
/// type or a missing element.
pugi::xml_node loadVtkXmlRoot(pugi::xml_document& document, std::string_view bytes, const std::string& source,
                              std::string_view type);

}  // namespace vrf::io::xml
