#pragma once
/// \file Internal to the io module: one VTK XML file (".vtu", ".vts", ".vtr", ".vti") as the
/// readers of its dataset types see it: the XML document, the encoding its VTKFile attributes
/// declare, the appended payload, and the decoding of DataArrays in every format VTK writes
/// (ascii, inline base64, appended raw or base64; zlib blocks; header_type UInt32 or UInt64;
/// either byte order), charged to the read's memory estimate before anything is allocated.
/// The dataset readers (vtu_reader.cpp, vtk_xml_structured_reader.cpp) derive from VtkXmlFile
/// and add only what their dataset type stores.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <pugixml.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/scalar_type.h"
#include "vrf/io/read_limits.h"
#include "vrf/mesh/data_array.h"
#include "vrf/mesh/skipped_array.h"

namespace vrf::io {
class MappedFile;
}  // namespace vrf::io

namespace vrf::io::xml {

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

/// A DataArray's type and NumberOfComponents, read (and checked) before its data.
struct ArrayLayout {
  ScalarType type = ScalarType::Float32;
  std::uint64_t components = 1;
};

/// Where decodeArray puts the decoded, host-endian bytes. `allocate(bytes)` is called once the
/// sizes are checked and the memory charged, before anything is inflated: it returns the final
/// array's storage (exactly `bytes` long) when that holds the file's values as they are, and the
/// bytes land there directly; or an empty span, and then `convert(firstByte, bytes)` receives
/// them in chunks of whole values, decoded byte `firstByte` onward, from several threads at
/// once (disjoint chunks, in no particular order; it must not throw).
struct ByteSink {
  std::function<std::span<std::uint8_t>(std::uint64_t bytes)> allocate;
  std::function<void(std::uint64_t firstByte, std::span<const std::uint8_t> bytes)> convert;
};

/// What an array must hold: `tuples` tuples, named by `basis` ("NumberOfPoints") in messages.
struct Expected {
  std::uint64_t tuples = 0;
  const char* basis = "";
};

/// The values of `array` converted to float (the precision vrf holds).
std::vector<float> toFloats(const RawArray& array);
/// The values as int64; detail::DecodeError for a floating type or a UInt64 above INT64_MAX.
std::vector<std::int64_t> toInt64(const RawArray& array);

/// A parsed VTK XML file and the decoding of its arrays. Errors are InputError
/// "<source>: <place>: <what>", the place naming the element and its line.
class VtkXmlFile {
 public:
  VtkXmlFile(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes);

  /// Charges the file to the memory estimate, parses the XML part and returns <VTKFile>.
  pugi::xml_node loadDocument();
  /// Reads version, byte_order, header_type, compressor and the <AppendedData> encoding; the
  /// caller has checked the dataset type first.
  void readEncodingAttributes(pugi::xml_node root);

  /// "line N" of a byte offset in the file, "" for a negative one.
  std::string lineAt(std::ptrdiff_t offset) const;
  /// "Piece 1 DataArray "U" (line 12)": names an element for messages.
  std::string placeOf(pugi::xml_node node) const;
  [[noreturn]] void fail(pugi::xml_node node, const std::string& what) const;

  /// A non-negative integer attribute; InputError if missing or malformed.
  std::uint64_t countAttribute(pugi::xml_node node, const char* name) const;

  /// Decodes a DataArray of expected.tuples tuples, in any format. Before anything is allocated,
  /// `heldBytesPerValue` per value (what the caller keeps: 4 for floats, 8 for int64) is charged
  /// to the memory estimate, and the decoded bytes must fit on top of it while they are converted.
  RawArray readArray(pugi::xml_node node, const Expected& expected, std::uint64_t heldBytesPerValue = 4) const;
  /// The type and components of a DataArray (InputError for a missing or unknown type, or a
  /// NumberOfComponents out of range), as readArray checks them first.
  ArrayLayout arrayLayout(pugi::xml_node node) const;
  /// readArray's decoding (same checks, charges and errors, in the same order) into `sink`:
  /// compressed blocks are inflated in parallel, and the first defect in file order is the one
  /// reported, whatever the thread count.
  void decodeArray(pugi::xml_node node, const ArrayLayout& layout, const Expected& expected,
                   std::uint64_t heldBytesPerValue, const ByteSink& sink) const;
  /// Decodes a DataArray as float values into the storage `allocate(valueCount)` returns (Float32
  /// data is inflated straight into it, other types converted block by block).
  void readFloats(pugi::xml_node node, const ArrayLayout& layout, const Expected& expected,
                  std::uint64_t heldBytesPerValue, const std::function<float*(std::size_t)>& allocate) const;
  /// A one-component integer array as int64.
  std::vector<std::int64_t> readIntegers(pugi::xml_node node, const Expected& expected) const;
  /// The DataArray child of `parent` with Name `name`; InputError if there is none.
  pugi::xml_node namedArray(pugi::xml_node parent, const char* name) const;

  /// Reads every DataArray of a PointData or CellData element into `fields` (names checked for
  /// duplicates first). An integer point array named "GlobalNodeIds" goes to `*globalNodeIds`
  /// instead, or is dropped when `globalNodeIds` is null.
  void readFields(pugi::xml_node data, const Expected& expected, bool pointData, mesh::FieldSet& fields,
                  std::vector<std::int64_t>* globalNodeIds) const;
  /// The arrays readFields passed over since the last call (types vrf does not read), in order.
  std::vector<mesh::SkippedArray> takeSkippedArrays() const;

  /// The character data of an element; ParaView puts <InformationKey> children before it.
  /// Returns a view of the document's text when there is one run of it (the usual case, and a
  /// large one for inline binary), else the runs joined in `storage`.
  static std::string_view textOf(pugi::xml_node node, std::string& storage);

  const std::string& source() const { return source_; }
  MemoryEstimate& memory() const { return memory_; }
  /// The bytes are this mapped file's: appended raw data read is handed back to it as the
  /// decoding goes (MappedFile::release), so that a load does not keep the whole file resident.
  void setMapping(const MappedFile* mapping) { mapping_ = mapping; }
  /// Messages name the piece ("Piece 1 ...") once a file holds more than one.
  void setPiece(bool multiPiece, std::size_t index) {
    multiPiece_ = multiPiece;
    pieceIndex_ = index;
  }

 protected:
  void readAppendedAttributes(pugi::xml_node node);

  std::string_view bytes_;
  const std::string& source_;
  std::string xml_;
  pugi::xml_document document_;
  Appended appended_;
  Encoding encoding_;
  const MappedFile* mapping_ = nullptr;
  bool multiPiece_ = false;
  std::size_t pieceIndex_ = 0;
  mutable MemoryEstimate memory_;  ///< Charged by the const decoding helpers.
  mutable std::vector<mesh::SkippedArray> skipped_;  ///< Filled by readFields.
};

}  // namespace vrf::io::xml
