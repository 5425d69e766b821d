#include "vrf/io/vtu_reader.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <pugixml.hpp>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "base64.h"
#include "vrf/core/error.h"
#include "vrf/core/scalar_type.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/mesh/mesh_builder.h"
#include "zlib_inflate.h"

namespace vrf::io {
namespace {

using detail::DecodeError;

/// Components per tuple above this are not a field anyone writes; refusing them keeps the count
/// arithmetic far from overflow.
constexpr std::uint64_t kMaxComponents = 4096;

/// How the file stores binary data (from the VTKFile attributes).
struct Encoding {
  bool swapBytes = false;       ///< File byte order differs from the host's.
  std::size_t headerBytes = 4;  ///< header_type UInt32 or UInt64.
  bool compressed = false;      ///< vtkZLibDataCompressor blocks.
};

/// The <AppendedData> payload: the bytes after its '_' marker.
struct Appended {
  bool present = false;
  bool base64 = false;
  std::string_view payload;
};

/// A decoded array: host-endian values of the file's type.
struct RawArray {
  ScalarType type = ScalarType::Float32;
  std::uint64_t components = 1;
  std::vector<std::uint8_t> bytes;
  std::size_t count() const { return bytes.size() / scalarSize(type); }
};

/// What an array must hold: `tuples` tuples, named by `basis` ("NumberOfPoints") in messages.
struct Expected {
  std::uint64_t tuples = 0;
  const char* basis = "";
};

/// Calls f(T{}) with the C++ type that `type` names.
template <class F>
void visitType(ScalarType type, F&& f) {
  switch (type) {
    case ScalarType::Int8:
      f(std::int8_t{});
      return;
    case ScalarType::UInt8:
      f(std::uint8_t{});
      return;
    case ScalarType::Int16:
      f(std::int16_t{});
      return;
    case ScalarType::UInt16:
      f(std::uint16_t{});
      return;
    case ScalarType::Int32:
      f(std::int32_t{});
      return;
    case ScalarType::UInt32:
      f(std::uint32_t{});
      return;
    case ScalarType::Int64:
      f(std::int64_t{});
      return;
    case ScalarType::UInt64:
      f(std::uint64_t{});
      return;
    case ScalarType::Float32:
      f(float{});
      return;
    case ScalarType::Float64:
      f(double{});
      return;
  }
}

std::optional<std::uint64_t> parseUnsigned(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  std::uint64_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

bool isSpace(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v'; }

/// Raw appended bytes, read with the same interface as Base64Decoder.
class RawStream {
 public:
  explicit RawStream(std::string_view bytes) : bytes_(bytes) {}
  void read(std::span<std::uint8_t> out) {
    if (out.size() > bytes_.size() - position_)
      throw DecodeError("appended data is truncated: needs " + std::to_string(out.size()) + " more bytes, " +
                        std::to_string(bytes_.size() - position_) + " remain");
    if (!out.empty()) std::memcpy(out.data(), bytes_.data() + position_, out.size());
    position_ += out.size();
  }
  std::size_t maxRemainingBytes() const { return bytes_.size() - position_; }

 private:
  std::string_view bytes_;
  std::size_t position_ = 0;
};

void swapElements(std::vector<std::uint8_t>& bytes, std::size_t size) {
  if (size < 2) return;
  for (std::size_t i = 0; i + size <= bytes.size(); i += size)
    std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(i), bytes.begin() + static_cast<std::ptrdiff_t>(i + size));
}

template <class Stream>
std::uint64_t readHeaderWord(Stream& stream, const Encoding& encoding) {
  std::uint8_t word[8] = {};
  stream.read(std::span<std::uint8_t>(word, encoding.headerBytes));
  std::uint64_t value = 0;
  const bool littleEndian = (std::endian::native == std::endian::little) != encoding.swapBytes;
  for (std::size_t i = 0; i < encoding.headerBytes; ++i) {
    const std::size_t shift = littleEndian ? i : encoding.headerBytes - 1 - i;
    value |= std::uint64_t{word[i]} << (8 * shift);
  }
  return value;
}

std::string countMismatch(std::uint64_t bytes, std::size_t elementSize, std::uint64_t expectedBytes,
                          const Expected& expected, std::uint64_t components) {
  return "holds " + std::to_string(bytes / elementSize) + " values, expected " +
         std::to_string(expectedBytes / elementSize) + " (" + expected.basis + " " + std::to_string(expected.tuples) +
         " x " + std::to_string(components) + " components)";
}

/// Reads one binary array (header, then data; zlib blocks when compressed) from `stream`.
/// Every size from the header is checked against `expectedBytes` and the bytes left before
/// anything is allocated.
/// `reserve` is called with the decoded size once the header is checked, before anything is
/// allocated or inflated: it throws when the memory budget cannot afford it.
template <class Stream, class Reserve>
std::vector<std::uint8_t> readBinary(Stream& stream, const Encoding& encoding, std::uint64_t expectedBytes,
                                     std::size_t elementSize, const Expected& expected, std::uint64_t components,
                                     const Reserve& reserve) {
  if (!encoding.compressed) {
    const std::uint64_t size = readHeaderWord(stream, encoding);
    if (size != expectedBytes) {
      if (size % elementSize != 0)
        throw DecodeError("declares " + std::to_string(size) + " bytes, not a whole number of " +
                          std::to_string(elementSize) + "-byte values");
      throw DecodeError(countMismatch(size, elementSize, expectedBytes, expected, components));
    }
    if (size > stream.maxRemainingBytes())
      throw DecodeError("declares " + std::to_string(size) + " bytes but only " +
                        std::to_string(stream.maxRemainingBytes()) + " remain (truncated data)");
    reserve(size);
    std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
    stream.read(bytes);
    return bytes;
  }
  const std::uint64_t blocks = readHeaderWord(stream, encoding);
  const std::uint64_t blockSize = readHeaderWord(stream, encoding);
  const std::uint64_t lastBlockSize = readHeaderWord(stream, encoding);
  if (blocks > stream.maxRemainingBytes() / encoding.headerBytes)
    throw DecodeError("compression header declares " + std::to_string(blocks) + " blocks, more than the data can hold");
  if (lastBlockSize > blockSize)
    throw DecodeError("compression header: last block size " + std::to_string(lastBlockSize) + " exceeds block size " +
                      std::to_string(blockSize));
  std::uint64_t total = 0;
  if (blocks > 0) {
    const std::uint64_t last = lastBlockSize == 0 ? blockSize : lastBlockSize;
    if (blockSize != 0 && blocks - 1 > (std::numeric_limits<std::uint64_t>::max() - last) / blockSize)
      throw DecodeError("compression header declares an impossible size");
    total = (blocks - 1) * blockSize + last;
  }
  if (total != expectedBytes) {
    if (total % elementSize != 0)
      throw DecodeError("declares " + std::to_string(total) + " uncompressed bytes, not a whole number of " +
                        std::to_string(elementSize) + "-byte values");
    throw DecodeError(countMismatch(total, elementSize, expectedBytes, expected, components));
  }
  std::vector<std::uint64_t> compressedSizes(static_cast<std::size_t>(blocks));
  std::uint64_t compressedTotal = 0;
  for (std::uint64_t block = 0; block < blocks; ++block) {
    const std::uint64_t size = readHeaderWord(stream, encoding);
    const std::uint64_t inflated = block + 1 == blocks && lastBlockSize != 0 ? lastBlockSize : blockSize;
    if (inflated > detail::maxInflatedSize(size))
      throw DecodeError("block " + std::to_string(block) + " claims " + std::to_string(inflated) + " bytes from " +
                        std::to_string(size) + " compressed bytes, beyond zlib's maximum ratio");
    // Checking each size first keeps the running total from overflowing.
    if (size > stream.maxRemainingBytes() || compressedTotal + size > stream.maxRemainingBytes())
      throw DecodeError("compressed blocks declare more bytes than remain (truncated data)");
    compressedTotal += size;
    compressedSizes[static_cast<std::size_t>(block)] = size;
  }
  reserve(total);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(total));
  std::vector<std::uint8_t> compressed;
  std::size_t position = 0;
  for (std::uint64_t block = 0; block < blocks; ++block) {
    const std::uint64_t inflated = block + 1 == blocks && lastBlockSize != 0 ? lastBlockSize : blockSize;
    compressed.resize(static_cast<std::size_t>(compressedSizes[static_cast<std::size_t>(block)]));
    stream.read(compressed);
    try {
      detail::inflateBlock(compressed,
                           std::span<std::uint8_t>(bytes).subspan(position, static_cast<std::size_t>(inflated)));
    } catch (const DecodeError& error) {
      throw DecodeError("block " + std::to_string(block) + ": " + error.what());
    }
    position += static_cast<std::size_t>(inflated);
  }
  return bytes;
}

template <class T>
bool parseToken(std::string_view token, T& value) {
  if (token.size() > 1 && token.front() == '+') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  if constexpr (std::is_floating_point_v<T>) {
    const auto result = std::from_chars(token.data(), end, value);
    // Out-of-range literals become infinities or zeros, as strtod would give them.
    if (result.ec == std::errc::result_out_of_range && result.ptr == end) {
      value = static_cast<T>(std::strtod(std::string(token).c_str(), nullptr));
      return true;
    }
    return result.ec == std::errc() && result.ptr == end;
  } else {
    const auto result = std::from_chars(token.data(), end, value);
    return result.ec == std::errc() && result.ptr == end;
  }
}

/// Parses whitespace-separated ascii values as `type`, stored host-endian.
std::vector<std::uint8_t> parseAscii(std::string_view text, ScalarType type, std::uint64_t expectedValues) {
  std::vector<std::uint8_t> bytes;
  const std::size_t size = scalarSize(type);
  // Every value takes at least two characters (digit and separator): cap the reservation by that.
  bytes.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(expectedValues, text.size() / 2 + 1)) * size);
  std::size_t position = 0;
  std::uint64_t index = 0;
  while (true) {
    while (position < text.size() && isSpace(text[position])) ++position;
    if (position == text.size()) break;
    const std::size_t start = position;
    while (position < text.size() && !isSpace(text[position])) ++position;
    const std::string_view token = text.substr(start, position - start);
    visitType(type, [&](auto tag) {
      using T = decltype(tag);
      T value{};
      if (!parseToken(token, value))
        throw DecodeError("value " + std::to_string(index) + " '" + std::string(token.substr(0, 40)) +
                          "' is not a valid " + std::string(xmlName(type)));
      const auto* first = reinterpret_cast<const std::uint8_t*>(&value);
      bytes.insert(bytes.end(), first, first + sizeof(T));
    });
    ++index;
  }
  return bytes;
}

std::vector<float> toFloats(const RawArray& array) {
  std::vector<float> values(array.count());
  visitType(array.type, [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t i = 0; i < values.size(); ++i) {
      T value;
      std::memcpy(&value, array.bytes.data() + i * sizeof(T), sizeof(T));
      values[i] = static_cast<float>(value);
    }
  });
  return values;
}

/// The values as int64; DecodeError for a floating type or a UInt64 above INT64_MAX.
std::vector<std::int64_t> toInt64(const RawArray& array) {
  if (isFloating(array.type)) throw DecodeError("must have an integer type, not " + std::string(xmlName(array.type)));
  std::vector<std::int64_t> values(array.count());
  visitType(array.type, [&](auto tag) {
    using T = decltype(tag);
    for (std::size_t i = 0; i < values.size(); ++i) {
      T value;
      std::memcpy(&value, array.bytes.data() + i * sizeof(T), sizeof(T));
      if constexpr (std::is_same_v<T, std::uint64_t>)
        if (value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
          throw DecodeError("value " + std::to_string(i) + " (" + std::to_string(value) + ") is out of range");
      values[i] = static_cast<std::int64_t>(value);
    }
  });
  return values;
}

/// Splits a .vtu into XML pugixml can parse and the appended payload, which is raw binary and
/// not XML: the XML keeps everything before <AppendedData>, that tag made empty, and a closing
/// </VTKFile>. Offsets in the XML text equal offsets in the file, so line numbers stay right.
struct SplitFile {
  std::string xml;
  Appended appended;
};

SplitFile splitAppended(std::string_view bytes, const std::string& source) {
  SplitFile split;
  const std::size_t tagStart = bytes.find("<AppendedData");
  if (tagStart == std::string_view::npos) {
    split.xml.assign(bytes);
    return split;
  }
  const std::size_t tagEnd = bytes.find('>', tagStart);
  if (tagEnd == std::string_view::npos) throwInputError(source, "AppendedData", "unterminated <AppendedData> tag");
  const bool selfClosing = bytes[tagEnd - 1] == '/';
  split.xml.assign(bytes.substr(0, selfClosing ? tagEnd - 1 : tagEnd));
  split.xml += "/></VTKFile>";
  if (selfClosing) return split;
  std::size_t marker = tagEnd + 1;
  while (marker < bytes.size() && isSpace(bytes[marker])) ++marker;
  if (marker >= bytes.size() || bytes[marker] != '_')
    throwInputError(source, "AppendedData", "missing the '_' that starts the appended data");
  split.appended.present = true;
  const std::size_t start = marker + 1;
  // Raw data may contain any byte, '<' included: its end is the last closing tag in the file.
  std::size_t end = bytes.rfind("</AppendedData>");
  if (end == std::string_view::npos || end < start) end = bytes.size();
  split.appended.payload = bytes.substr(start, end - start);
  return split;
}

class VtuParser {
 public:
  VtuParser(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes)
      : bytes_(bytes), source_(source), memory_(memoryBudgetBytes, source) {}

  mesh::HexMesh parse() {
    // The file's bytes, and the copy of its XML part that pugixml parses in place.
    memory_.add(saturatingProduct(bytes_.size(), 2), "", "the file");
    SplitFile split = splitAppended(bytes_, source_);
    xml_ = std::move(split.xml);
    appended_ = split.appended;
    const pugi::xml_parse_result result = document_.load_buffer_inplace(xml_.data(), xml_.size());
    if (!result) throwInputError(source_, lineAt(result.offset), std::string("XML error: ") + result.description());
    const pugi::xml_node root = document_.child("VTKFile");
    if (!root) throwInputError(source_, "", "no <VTKFile> root element (not a VTK XML file)");
    readFileAttributes(root);
    readAppendedAttributes(root.child("AppendedData"));
    const pugi::xml_node grid = root.child("UnstructuredGrid");
    if (!grid) throwInputError(source_, placeOf(root), "no <UnstructuredGrid> element");
    std::vector<pugi::xml_node> pieceNodes;
    for (pugi::xml_node piece : grid.children("Piece")) pieceNodes.push_back(piece);
    if (pieceNodes.empty()) throwInputError(source_, placeOf(grid), "no <Piece> element");
    multiPiece_ = pieceNodes.size() > 1;
    std::vector<mesh::HexMesh> pieces;
    for (std::size_t i = 0; i < pieceNodes.size(); ++i) {
      pieceIndex_ = i;
      pieces.push_back(readPiece(pieceNodes[i]));
    }
    if (pieces.size() == 1) return std::move(pieces.front());
    // Merging copies what the pieces hold.
    std::uint64_t held = 0;
    for (const mesh::HexMesh& piece : pieces) held += piece.memoryBytes();
    memory_.add(held, "UnstructuredGrid", "merging the pieces");
    return mergePieces(std::move(pieces), source_);
  }

 private:
  std::string lineAt(std::ptrdiff_t offset) const {
    if (offset < 0) return "";
    const auto end = std::min(static_cast<std::size_t>(offset), bytes_.size());
    const auto lines = std::count(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(end), '\n');
    return "line " + std::to_string(lines + 1);
  }

  /// "Piece 1 DataArray "U" (line 12)": names an element for messages.
  std::string placeOf(pugi::xml_node node) const {
    std::string place = multiPiece_ ? "Piece " + std::to_string(pieceIndex_) + " " : "";
    const pugi::xml_attribute name = node.attribute("Name");
    // The coordinate array is often unnamed: "Points DataArray" still says which one it is.
    if (!name && std::string_view(node.name()) == "DataArray" && node.parent())
      place += std::string(node.parent().name()) + " ";
    place += node.name();
    if (name) place += " \"" + std::string(name.value()) + "\"";
    const std::string line = lineAt(node.offset_debug());
    if (!line.empty()) place += " (" + line + ")";
    return place;
  }

  [[noreturn]] void fail(pugi::xml_node node, const std::string& what) const {
    throwInputError(source_, placeOf(node), what);
  }

  void readFileAttributes(pugi::xml_node root) {
    const std::string_view type = root.attribute("type").value();
    if (type == "PUnstructuredGrid") fail(root, "type is PUnstructuredGrid: this is a .pvtu, read it as one");
    if (type != "UnstructuredGrid")
      fail(root, "type '" + std::string(type) + "' is not supported (expected UnstructuredGrid)");
    if (const pugi::xml_attribute version = root.attribute("version")) {
      const std::string_view text = version.value();
      const std::size_t dot = text.find('.');
      const auto major = parseUnsigned(text.substr(0, dot));
      const auto minor =
          dot == std::string_view::npos ? std::optional<std::uint64_t>(0) : parseUnsigned(text.substr(dot + 1));
      if (!major || !minor || *major > 2 || (*major == 2 && *minor > 2))
        fail(root, "version '" + std::string(text) + "' is not supported (known: 0.1 to 2.2)");
    }
    const std::string_view order = root.attribute("byte_order").as_string("LittleEndian");
    if (order != "LittleEndian" && order != "BigEndian")
      fail(root, "byte_order '" + std::string(order) + "' is not LittleEndian or BigEndian");
    const bool fileLittle = order == "LittleEndian";
    encoding_.swapBytes = fileLittle != (std::endian::native == std::endian::little);
    const std::string_view header = root.attribute("header_type").as_string("UInt32");
    if (header != "UInt32" && header != "UInt64")
      fail(root, "header_type '" + std::string(header) + "' is not supported (expected UInt32 or UInt64)");
    encoding_.headerBytes = header == "UInt64" ? 8 : 4;
    const std::string_view compressor = root.attribute("compressor").value();
    if (!compressor.empty() && compressor != "vtkZLibDataCompressor")
      fail(root, "compressor '" + std::string(compressor) +
                     "' is not supported (only vtkZLibDataCompressor; re-save the file with zlib or no compression)");
    encoding_.compressed = !compressor.empty();
  }

  void readAppendedAttributes(pugi::xml_node node) {
    if (!node) return;
    const std::string_view encoding = node.attribute("encoding").as_string("raw");
    if (encoding != "raw" && encoding != "base64")
      fail(node, "encoding '" + std::string(encoding) + "' is not raw or base64");
    appended_.base64 = encoding == "base64";
  }

  std::uint64_t countAttribute(pugi::xml_node node, const char* name) const {
    const pugi::xml_attribute attribute = node.attribute(name);
    if (!attribute) fail(node, std::string("missing ") + name);
    const auto value = parseUnsigned(attribute.value());
    if (!value) fail(node, std::string(name) + " '" + attribute.value() + "' is not a non-negative integer");
    return *value;
  }

  /// Decodes a DataArray of expected.tuples tuples, in any format. Before anything is allocated,
  /// `heldBytesPerValue` per value (what the caller keeps: 4 for floats, 8 for int64) is charged
  /// to the memory estimate, and the decoded bytes must fit on top of it while they are converted.
  RawArray readArray(pugi::xml_node node, const Expected& expected, std::uint64_t heldBytesPerValue = 4) const {
    RawArray array;
    const pugi::xml_attribute typeAttribute = node.attribute("type");
    if (!typeAttribute) fail(node, "missing type");
    const auto type = parseXmlScalarType(typeAttribute.value());
    if (!type) fail(node, "unknown type '" + std::string(typeAttribute.value()) + "'");
    array.type = *type;
    if (node.attribute("NumberOfComponents")) {
      array.components = countAttribute(node, "NumberOfComponents");
      if (array.components == 0 || array.components > kMaxComponents)
        fail(node, "NumberOfComponents " + std::to_string(array.components) + " is out of range [1, " +
                       std::to_string(kMaxComponents) + "]");
    }
    const std::size_t elementSize = scalarSize(array.type);
    // tuples <= 2^32 and components <= 4096 keep this product far below 2^64.
    const std::uint64_t expectedValues = expected.tuples * array.components;
    const std::uint64_t expectedBytes = expectedValues * elementSize;
    const std::string_view format = node.attribute("format").value();
    // What the caller keeps stays charged; the decoded buffer only while it is converted.
    const auto reserve = [&](std::uint64_t decodedBytes) {
      const std::string place = placeOf(node);
      memory_.add(saturatingProduct(decodedBytes / elementSize, heldBytesPerValue), place, "this array");
      memory_.require(decodedBytes, place, "this array");
    };
    try {
      std::string storage;
      if (format == "ascii") {
        // Each ascii value takes at least two characters: the text bounds what it can hold.
        std::string_view text = textOf(node, storage);
        reserve(std::min<std::uint64_t>(expectedValues, text.size() / 2 + 1) * elementSize);
        array.bytes = parseAscii(text, array.type, expectedValues);
        if (array.count() != expectedValues)
          throw DecodeError(countMismatch(array.bytes.size(), elementSize, expectedBytes, expected, array.components));
        return array;
      }
      if (format == "binary") {
        detail::Base64Decoder stream(textOf(node, storage));
        array.bytes = readBinary(stream, encoding_, expectedBytes, elementSize, expected, array.components, reserve);
      } else if (format == "appended") {
        if (!appended_.present) fail(node, "format is appended but the file has no <AppendedData> section");
        const std::uint64_t offset = countAttribute(node, "offset");
        if (offset > appended_.payload.size())
          fail(node, "offset " + std::to_string(offset) + " is past the end of the appended data (" +
                         std::to_string(appended_.payload.size()) + " bytes)");
        const std::string_view payload = appended_.payload.substr(static_cast<std::size_t>(offset));
        if (appended_.base64) {
          detail::Base64Decoder stream(payload);
          array.bytes = readBinary(stream, encoding_, expectedBytes, elementSize, expected, array.components, reserve);
        } else {
          RawStream stream(payload);
          array.bytes = readBinary(stream, encoding_, expectedBytes, elementSize, expected, array.components, reserve);
        }
      } else {
        fail(node, format.empty() ? "missing format"
                                  : "format '" + std::string(format) + "' is not ascii, binary or appended");
      }
    } catch (const DecodeError& error) {
      fail(node, error.what());
    }
    if (encoding_.swapBytes) swapElements(array.bytes, elementSize);
    return array;
  }

  /// The character data of an element; ParaView puts <InformationKey> children before it.
  /// Returns a view of the document's text when there is one run of it (the usual case, and a
  /// large one for inline binary), else the runs joined in `storage`.
  static std::string_view textOf(pugi::xml_node node, std::string& storage) {
    std::string_view single;
    std::size_t runs = 0;
    for (pugi::xml_node child : node.children()) {
      if (child.type() != pugi::node_pcdata && child.type() != pugi::node_cdata) continue;
      if (++runs == 1) {
        single = child.value();
        continue;
      }
      if (runs == 2) storage.assign(single);
      // Runs are separated by elements; a space keeps ascii values on either side apart.
      storage += ' ';
      storage += child.value();
    }
    return runs <= 1 ? single : std::string_view(storage);
  }

  std::vector<std::int64_t> readIntegers(pugi::xml_node node, const Expected& expected) const {
    RawArray array = readArray(node, expected, sizeof(std::int64_t));
    if (array.components != 1) fail(node, "NumberOfComponents must be 1, not " + std::to_string(array.components));
    try {
      return toInt64(array);
    } catch (const DecodeError& error) {
      fail(node, error.what());
    }
  }

  pugi::xml_node namedArray(pugi::xml_node parent, const char* name) const {
    for (pugi::xml_node array : parent.children("DataArray"))
      if (std::string_view(array.attribute("Name").value()) == name) return array;
    fail(parent, std::string("missing DataArray \"") + name + "\"");
  }

  mesh::HexMesh readPiece(pugi::xml_node piece) {
    const std::uint64_t pointCount = countAttribute(piece, "NumberOfPoints");
    const std::uint64_t cellCount = countAttribute(piece, "NumberOfCells");
    if (pointCount > mesh::kMaxNodes)
      fail(piece, "NumberOfPoints " + std::to_string(pointCount) + " exceeds the 32-bit limit of " +
                      std::to_string(mesh::kMaxNodes) + "; split the mesh into pieces (.pvtu)");
    if (cellCount > mesh::kMaxCells)
      fail(piece, "NumberOfCells " + std::to_string(cellCount) + " exceeds the 32-bit limit of " +
                      std::to_string(mesh::kMaxCells) + "; split the mesh into pieces (.pvtu)");
    mesh::MeshBuilder builder(source_);
    builder.setPoints(readPoints(piece, pointCount));
    readCells(piece, pointCount, cellCount, builder);
    readFields(piece.child("PointData"), {pointCount, "NumberOfPoints"}, true, builder);
    // VTK names the array of VTK_LAGRANGE_HEXAHEDRON orders in this attribute.
    if (const pugi::xml_attribute degrees = piece.child("CellData").attribute("HigherOrderDegrees"))
      builder.setHigherOrderDegreesArray(degrees.value());
    readFields(piece.child("CellData"), {cellCount, "NumberOfCells"}, false, builder);
    return builder.finish();
  }

  std::vector<Vec3f> readPoints(pugi::xml_node piece, std::uint64_t pointCount) const {
    const pugi::xml_node points = piece.child("Points");
    if (!points) {
      if (pointCount == 0) return {};
      fail(piece, "missing <Points>");
    }
    const pugi::xml_node node = points.child("DataArray");
    if (!node) fail(points, "missing DataArray");
    // Held: the floats, then the Vec3f points built from them.
    const RawArray array = readArray(node, {pointCount, "NumberOfPoints"}, 2 * sizeof(float));
    if (array.components != 3) fail(node, "NumberOfComponents must be 3, not " + std::to_string(array.components));
    const std::vector<float> values = toFloats(array);
    std::vector<Vec3f> result(static_cast<std::size_t>(pointCount));
    for (std::size_t i = 0; i < result.size(); ++i)
      result[i] = Vec3f(values[3 * i], values[3 * i + 1], values[3 * i + 2]);
    return result;
  }

  void readCells(pugi::xml_node piece, std::uint64_t pointCount, std::uint64_t cellCount,
                 mesh::MeshBuilder& builder) const {
    const pugi::xml_node cells = piece.child("Cells");
    if (!cells) {
      if (cellCount == 0) return;
      fail(piece, "missing <Cells>");
    }
    // faces/faceoffsets only describe VTK_POLYHEDRON cells, which the builder rejects anyway.
    const pugi::xml_node offsetsNode = namedArray(cells, "offsets");
    const std::vector<std::int64_t> offsets = readIntegers(offsetsNode, {cellCount, "NumberOfCells"});
    std::int64_t previous = 0;
    for (std::size_t cell = 0; cell < offsets.size(); ++cell) {
      if (offsets[cell] < previous)
        fail(offsetsNode, "offsets must not decrease: cell " + std::to_string(cell) + " ends at " +
                              std::to_string(offsets[cell]) + " after " + std::to_string(previous));
      previous = offsets[cell];
    }
    const pugi::xml_node typesNode = namedArray(cells, "types");
    const std::vector<std::int64_t> types = readIntegers(typesNode, {cellCount, "NumberOfCells"});
    const pugi::xml_node connectivityNode = namedArray(cells, "connectivity");
    const std::vector<std::int64_t> connectivity =
        readIntegers(connectivityNode, {static_cast<std::uint64_t>(previous), "the last offset"});
    for (std::size_t i = 0; i < connectivity.size(); ++i)
      if (connectivity[i] < 0 || static_cast<std::uint64_t>(connectivity[i]) >= pointCount)
        fail(connectivityNode, "node id " + std::to_string(connectivity[i]) + " at index " + std::to_string(i) +
                                   " is out of range [0, " + std::to_string(pointCount) + ")");
    builder.reserveCells(cellCount);
    std::int64_t begin = 0;
    for (std::size_t cell = 0; cell < offsets.size(); ++cell) {
      if (types[cell] < 0 || types[cell] > 255)
        fail(typesNode, "cell " + std::to_string(cell) + " has invalid type code " + std::to_string(types[cell]));
      const std::span<const std::int64_t> nodes(connectivity.data() + begin,
                                                static_cast<std::size_t>(offsets[cell] - begin));
      builder.addCell(cell, static_cast<int>(types[cell]), nodes);
      begin = offsets[cell];
    }
  }

  void readFields(pugi::xml_node data, const Expected& expected, bool pointData, mesh::MeshBuilder& builder) const {
    if (!data) return;
    // Names are checked for every array before any is decoded: a duplicate costs nothing to find.
    std::map<std::string, pugi::xml_node> seen;
    for (pugi::xml_node node : data.children("DataArray")) {
      const std::string name = node.attribute("Name").value();
      if (name.empty()) fail(node, "DataArray without a Name");
      const auto [earlier, inserted] = seen.emplace(name, node);
      if (!inserted)
        fail(node, std::string(data.name()) + " holds a second array named \"" + name + "\" (the first is " +
                       placeOf(earlier->second) + "): rename one");
    }
    for (pugi::xml_node node : data.children("DataArray")) {
      const std::string name = node.attribute("Name").value();
      RawArray array = readArray(node, expected);
      if (pointData && name == "GlobalNodeIds" && !isFloating(array.type)) {
        if (array.components != 1) fail(node, "NumberOfComponents must be 1, not " + std::to_string(array.components));
        try {
          builder.globalNodeIds() = toInt64(array);
        } catch (const DecodeError& error) {
          fail(node, error.what());
        }
        continue;
      }
      mesh::DataArray field;
      field.name = name;
      field.components = static_cast<int>(array.components);
      field.values = toFloats(array);
      field.sourceType = array.type;
      (pointData ? builder.pointData() : builder.cellData()).add(std::move(field));
    }
  }

  std::string_view bytes_;
  const std::string& source_;
  std::string xml_;
  pugi::xml_document document_;
  Appended appended_;
  Encoding encoding_;
  bool multiPiece_ = false;
  std::size_t pieceIndex_ = 0;
  mutable MemoryEstimate memory_;  ///< Charged by the const decoding helpers.
};

}  // namespace

mesh::HexMesh parseVtu(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes) {
  return VtuParser(bytes, source, memoryBudgetBytes).parse();
}

}  // namespace vrf::io
