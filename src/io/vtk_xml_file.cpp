#include "vtk_xml_file.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "base64.h"
#include "vrf/core/error.h"
#include "vrf/core/huge_pages.h"
#include "vrf/core/parallel_first_touch.h"
#include "vrf/core/parallel.h"
#include "vrf/io/mapped_file.h"
#include "zlib_inflate.h"

namespace vrf::io::xml {
namespace {

using detail::DecodeError;

/// Components per tuple above this are not a field anyone writes; refusing them keeps the count
/// arithmetic far from overflow.
constexpr std::uint64_t kMaxComponents = 4096;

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

/// Raw appended bytes, read with the same interface as Base64Decoder, plus views of the bytes
/// themselves (take), so that nothing is copied before it is decoded, and the hand-back of the
/// pages read so far when the bytes are a mapped file.
class RawStream {
 public:
  RawStream(std::string_view bytes, const MappedFile* mapping) : bytes_(bytes), mapping_(mapping) {}
  void read(std::span<std::uint8_t> out) {
    const std::string_view view = take(out.size());
    if (!out.empty()) std::memcpy(out.data(), view.data(), out.size());
  }
  /// The next `size` bytes, in place.
  std::string_view take(std::size_t size) {
    if (size > bytes_.size() - position_)
      throw DecodeError("appended data is truncated: needs " + std::to_string(size) + " more bytes, " +
                        std::to_string(bytes_.size() - position_) + " remain");
    const std::string_view view = bytes_.substr(position_, size);
    position_ += size;
    return view;
  }
  std::size_t maxRemainingBytes() const { return bytes_.size() - position_; }
  /// Gives the mapped file's pages up to the current position back (see MappedFile::release).
  void releaseConsumed() {
    if (mapping_ != nullptr) mapping_->release(bytes_.substr(released_, position_ - released_));
    released_ = position_;
  }

 private:
  std::string_view bytes_;
  const MappedFile* mapping_;
  std::size_t position_ = 0;
  std::size_t released_ = 0;
};

/// Decoded bytes are handed on in chunks of about this size (a whole number of values), and
/// compressed blocks are inflated in batches of about this many compressed bytes: large enough
/// that every thread has work, small enough that the window of the file held stays bounded.
constexpr std::size_t kChunkBytes = std::size_t{1} << 20;
constexpr std::size_t kBatchBytes = std::size_t{32} << 20;

void swapElements(std::span<std::uint8_t> bytes, std::size_t size) {
  if (size < 2) return;
  for (std::size_t i = 0; i + size <= bytes.size(); i += size)
    std::reverse(bytes.begin() + static_cast<std::ptrdiff_t>(i), bytes.begin() + static_cast<std::ptrdiff_t>(i + size));
}

/// The chunk length used for `elementSize`-byte values: kChunkBytes rounded down to whole values.
std::size_t chunkBytes(std::size_t elementSize) { return kChunkBytes / elementSize * elementSize; }

/// Byte-swaps `bytes` in place, in parallel chunks.
void swapInParallel(std::span<std::uint8_t> bytes, std::size_t elementSize) {
  if (elementSize < 2) return;
  const std::size_t chunk = chunkBytes(elementSize);
  parallelForChunks(bytes.size(), chunk, [&](std::size_t begin, std::size_t end) {
    swapElements(bytes.subspan(begin, end - begin), elementSize);
  });
}

/// Hands `bytes` (host order unless `swap`), decoded byte `first` onward, to `sink.convert` in
/// parallel chunks of whole values.
void convertInParallel(const ByteSink& sink, std::uint64_t first, std::span<const std::uint8_t> bytes,
                       std::size_t elementSize, bool swap) {
  const std::size_t chunk = chunkBytes(elementSize);
  parallelForChunks(bytes.size(), chunk, [&](std::size_t begin, std::size_t end) {
    const std::span<const std::uint8_t> part = bytes.subspan(begin, end - begin);
    if (!swap || elementSize < 2) {
      sink.convert(first + begin, part);
      return;
    }
    std::vector<std::uint8_t> scratch(part.begin(), part.end());
    swapElements(scratch, elementSize);
    sink.convert(first + begin, scratch);
  });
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

/// The uncompressed data of `size` bytes from `stream`, into `sink`.
template <class Stream>
void readUncompressed(Stream& stream, const Encoding& encoding, std::uint64_t size, std::size_t elementSize,
                      const ByteSink& sink) {
  const std::span<std::uint8_t> direct = sink.allocate(size);
  const bool swap = encoding.swapBytes && elementSize > 1;
  if constexpr (std::is_same_v<Stream, RawStream>) {
    // Window by window, so that the file's pages read can be given back as the decoding goes.
    const std::size_t window = kBatchBytes / elementSize * elementSize;
    for (std::uint64_t done = 0; done < size;) {
      const auto length = static_cast<std::size_t>(std::min<std::uint64_t>(window, size - done));
      const std::string_view view = stream.take(length);
      const std::span<const std::uint8_t> source(reinterpret_cast<const std::uint8_t*>(view.data()), view.size());
      if (!direct.empty()) {
        const std::span<std::uint8_t> target = direct.subspan(static_cast<std::size_t>(done), length);
        parallelForChunks(length, chunkBytes(elementSize), [&](std::size_t begin, std::size_t end) {
          std::memcpy(target.data() + begin, source.data() + begin, end - begin);
          if (swap) swapElements(target.subspan(begin, end - begin), elementSize);
        });
      } else {
        convertInParallel(sink, done, source, elementSize, swap);
      }
      stream.releaseConsumed();
      done += length;
    }
  } else {
    if (!direct.empty()) {
      stream.read(direct);
      if (swap) swapInParallel(direct, elementSize);
      return;
    }
    std::vector<std::uint8_t> scratch(static_cast<std::size_t>(std::min<std::uint64_t>(size, kBatchBytes / elementSize * elementSize)));
    for (std::uint64_t done = 0; done < size;) {
      const auto length = static_cast<std::size_t>(std::min<std::uint64_t>(scratch.size(), size - done));
      const std::span<std::uint8_t> part(scratch.data(), length);
      stream.read(part);
      if (swap) swapInParallel(part, elementSize);
      convertInParallel(sink, done, part, elementSize, false);
      done += length;
    }
  }
}

/// Reads one binary array (header, then data; zlib blocks when compressed) from `stream` into
/// `sink`. Every size from the header is checked against `expectedBytes` and the bytes left
/// before anything is allocated.
/// `reserve` is called with the decoded size once the header is checked, before anything is
/// allocated or inflated: it throws when the memory budget cannot afford it.
/// Compressed blocks are inflated in parallel, batch by batch; of the blocks that fail, the
/// first in the file is the one reported, whatever the thread count.
template <class Stream, class Reserve>
void readBinary(Stream& stream, const Encoding& encoding, std::uint64_t expectedBytes, std::size_t elementSize,
                const Expected& expected, std::uint64_t components, const Reserve& reserve, const ByteSink& sink) {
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
    readUncompressed(stream, encoding, size, elementSize, sink);
    return;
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
  std::span<std::uint8_t> direct = sink.allocate(total);
  // Blocks that split values cannot be converted one by one: they are inflated whole first.
  std::vector<std::uint8_t> whole;
  const bool blockwise = direct.empty() && blockSize % elementSize == 0;
  if (direct.empty() && !blockwise) {
    whole.resize(static_cast<std::size_t>(total));
    direct = whole;
  }
  const bool swap = encoding.swapBytes && elementSize > 1;
  std::vector<std::uint8_t> batchBytes;  // the compressed batch, when the stream decodes (base64)
  std::vector<std::string> failures;
  for (std::uint64_t batchBegin = 0; batchBegin < blocks;) {
    // The batch: whole blocks up to kBatchBytes of compressed data (at least one block).
    std::uint64_t batchEnd = batchBegin;
    std::size_t batchSize = 0;
    while (batchEnd < blocks && (batchEnd == batchBegin || batchSize + compressedSizes[static_cast<std::size_t>(batchEnd)] <= kBatchBytes))
      batchSize += static_cast<std::size_t>(compressedSizes[static_cast<std::size_t>(batchEnd++)]);
    std::span<const std::uint8_t> compressed;
    // A stream that decodes (base64) may fail inside the batch: the blocks before are inflated
    // first, so that a corrupt block before the bad text is reported, as reading block by block would.
    std::optional<DecodeError> readFailure;
    if constexpr (std::is_same_v<Stream, RawStream>) {
      const std::string_view view = stream.take(batchSize);
      compressed = {reinterpret_cast<const std::uint8_t*>(view.data()), view.size()};
    } else {
      batchBytes.resize(batchSize);
      std::size_t offset = 0;
      for (std::uint64_t block = batchBegin; block < batchEnd; ++block) {
        const auto size = static_cast<std::size_t>(compressedSizes[static_cast<std::size_t>(block)]);
        try {
          stream.read(std::span<std::uint8_t>(batchBytes).subspan(offset, size));
        } catch (const DecodeError& error) {
          readFailure = error;
          batchEnd = block;
          break;
        }
        offset += size;
      }
      compressed = batchBytes;
    }
    const auto count = static_cast<std::size_t>(batchEnd - batchBegin);
    std::vector<std::size_t> starts(count + 1, 0);
    for (std::size_t i = 0; i < count; ++i)
      starts[i + 1] = starts[i] + static_cast<std::size_t>(compressedSizes[static_cast<std::size_t>(batchBegin) + i]);
    failures.assign(count, std::string());
    parallelForChunks(count, 1, [&](std::size_t begin, std::size_t end) {
      std::vector<std::uint8_t> scratch;
      for (std::size_t i = begin; i < end; ++i) {
        const std::uint64_t block = batchBegin + i;
        const std::uint64_t inflated = block + 1 == blocks && lastBlockSize != 0 ? lastBlockSize : blockSize;
        const std::uint64_t position = block * blockSize;
        const std::span<const std::uint8_t> input = compressed.subspan(starts[i], starts[i + 1] - starts[i]);
        try {
          if (!blockwise) {
            const std::span<std::uint8_t> target =
                direct.subspan(static_cast<std::size_t>(position), static_cast<std::size_t>(inflated));
            detail::inflateBlock(input, target);
          } else {
            scratch.resize(static_cast<std::size_t>(inflated));
            detail::inflateBlock(input, scratch);
            if (swap) swapElements(scratch, elementSize);
            sink.convert(position, scratch);
          }
        } catch (const DecodeError& error) {
          failures[i] = "block " + std::to_string(block) + ": " + error.what();
        }
      }
    });
    for (const std::string& failure : failures)
      if (!failure.empty()) throw DecodeError(failure);
    if (readFailure) throw *readFailure;
    if constexpr (std::is_same_v<Stream, RawStream>) stream.releaseConsumed();
    batchBegin = batchEnd;
  }
  if (blockwise) return;
  if (swap) swapInParallel(direct, elementSize);
  if (!whole.empty()) convertInParallel(sink, 0, whole, elementSize, false);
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

}  // namespace

std::vector<float> toFloats(const RawArray& array) {
  std::vector<float> values;
  resizeInHugePages(values, array.count());
  visitType(array.type, [&](auto tag) {
    using T = decltype(tag);
    parallelForChunks(values.size(), kChunkBytes / sizeof(float), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        T value;
        std::memcpy(&value, array.bytes.data() + i * sizeof(T), sizeof(T));
        values[i] = static_cast<float>(value);
      }
    });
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

VtkXmlFile::VtkXmlFile(std::string_view bytes, const std::string& source, std::uint64_t memoryBudgetBytes)
    : bytes_(bytes), source_(source), memory_(memoryBudgetBytes, source) {}

pugi::xml_node VtkXmlFile::loadDocument() {
  // The copy of the file's XML part that pugixml parses in place (everything before
  // <AppendedData>), and the file's bytes unless they are mapped: a mapped file's pages are the
  // kernel's page cache, released as the raw appended data is consumed.
  const std::size_t appendedTag = bytes_.find("<AppendedData");
  const std::uint64_t xmlBytes = appendedTag == std::string_view::npos ? bytes_.size() : appendedTag;
  memory_.add(xmlBytes + (mapping_ != nullptr ? 0 : bytes_.size()), "", "the file");
  SplitFile split = splitAppended(bytes_, source_);
  xml_ = std::move(split.xml);
  appended_ = split.appended;
  const pugi::xml_parse_result result = document_.load_buffer_inplace(xml_.data(), xml_.size());
  if (!result) throwInputError(source_, lineAt(result.offset), std::string("XML error: ") + result.description());
  const pugi::xml_node root = document_.child("VTKFile");
  if (!root) throwInputError(source_, "", "no <VTKFile> root element (not a VTK XML file)");
  return root;
}

std::string VtkXmlFile::lineAt(std::ptrdiff_t offset) const {
  if (offset < 0) return "";
  const auto end = std::min(static_cast<std::size_t>(offset), bytes_.size());
  const auto lines = std::count(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(end), '\n');
  return "line " + std::to_string(lines + 1);
}

std::string VtkXmlFile::placeOf(pugi::xml_node node) const {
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

void VtkXmlFile::fail(pugi::xml_node node, const std::string& what) const {
  throwInputError(source_, placeOf(node), what);
}


void VtkXmlFile::readEncodingAttributes(pugi::xml_node root) {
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
  readAppendedAttributes(root.child("AppendedData"));
}

void VtkXmlFile::readAppendedAttributes(pugi::xml_node node) {
  if (!node) return;
  const std::string_view encoding = node.attribute("encoding").as_string("raw");
  if (encoding != "raw" && encoding != "base64")
    fail(node, "encoding '" + std::string(encoding) + "' is not raw or base64");
  appended_.base64 = encoding == "base64";
}

std::uint64_t VtkXmlFile::countAttribute(pugi::xml_node node, const char* name) const {
  const pugi::xml_attribute attribute = node.attribute(name);
  if (!attribute) fail(node, std::string("missing ") + name);
  const auto value = parseUnsigned(attribute.value());
  if (!value) fail(node, std::string(name) + " '" + attribute.value() + "' is not a non-negative integer");
  return *value;
}

ArrayLayout VtkXmlFile::arrayLayout(pugi::xml_node node) const {
  ArrayLayout layout;
  const pugi::xml_attribute typeAttribute = node.attribute("type");
  if (!typeAttribute) fail(node, "missing type");
  const auto type = parseXmlScalarType(typeAttribute.value());
  if (!type) fail(node, "unknown type '" + std::string(typeAttribute.value()) + "'");
  layout.type = *type;
  if (node.attribute("NumberOfComponents")) {
    layout.components = countAttribute(node, "NumberOfComponents");
    if (layout.components == 0 || layout.components > kMaxComponents)
      fail(node, "NumberOfComponents " + std::to_string(layout.components) + " is out of range [1, " +
                     std::to_string(kMaxComponents) + "]");
  }
  return layout;
}

void VtkXmlFile::decodeArray(pugi::xml_node node, const ArrayLayout& layout, const Expected& expected,
                             std::uint64_t heldBytesPerValue, const ByteSink& sink) const {
  const std::size_t elementSize = scalarSize(layout.type);
  // tuples <= 2^32 and components <= 4096 keep this product far below 2^64.
  const std::uint64_t expectedValues = expected.tuples * layout.components;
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
      const std::vector<std::uint8_t> bytes = parseAscii(text, layout.type, expectedValues);
      if (bytes.size() / elementSize != expectedValues)
        throw DecodeError(countMismatch(bytes.size(), elementSize, expectedBytes, expected, layout.components));
      const std::span<std::uint8_t> direct = sink.allocate(bytes.size());
      if (!direct.empty())
        std::memcpy(direct.data(), bytes.data(), bytes.size());
      else
        convertInParallel(sink, 0, bytes, elementSize, false);
      return;
    }
    if (format == "binary") {
      detail::Base64Decoder stream(textOf(node, storage));
      readBinary(stream, encoding_, expectedBytes, elementSize, expected, layout.components, reserve, sink);
    } else if (format == "appended") {
      if (!appended_.present) fail(node, "format is appended but the file has no <AppendedData> section");
      const std::uint64_t offset = countAttribute(node, "offset");
      if (offset > appended_.payload.size())
        fail(node, "offset " + std::to_string(offset) + " is past the end of the appended data (" +
                       std::to_string(appended_.payload.size()) + " bytes)");
      const std::string_view payload = appended_.payload.substr(static_cast<std::size_t>(offset));
      if (appended_.base64) {
        detail::Base64Decoder stream(payload);
        readBinary(stream, encoding_, expectedBytes, elementSize, expected, layout.components, reserve, sink);
      } else {
        RawStream stream(payload, mapping_);
        readBinary(stream, encoding_, expectedBytes, elementSize, expected, layout.components, reserve, sink);
      }
    } else {
      fail(node, format.empty() ? "missing format"
                                : "format '" + std::string(format) + "' is not ascii, binary or appended");
    }
  } catch (const DecodeError& error) {
    fail(node, error.what());
  }
}

/// Decodes a DataArray of expected.tuples tuples, in any format. Before anything is allocated,
/// `heldBytesPerValue` per value (what the caller keeps: 4 for floats, 8 for int64) is charged
/// to the memory estimate, and the decoded bytes must fit on top of it while they are converted.
RawArray VtkXmlFile::readArray(pugi::xml_node node, const Expected& expected, std::uint64_t heldBytesPerValue) const {
  const ArrayLayout layout = arrayLayout(node);
  RawArray array;
  array.type = layout.type;
  array.components = layout.components;
  ByteSink sink;
  sink.allocate = [&](std::uint64_t bytes) {
    resizeInHugePages(array.bytes, static_cast<std::size_t>(bytes));
    return std::span<std::uint8_t>(array.bytes);
  };
  decodeArray(node, layout, expected, heldBytesPerValue, sink);
  return array;
}

void VtkXmlFile::readFloats(pugi::xml_node node, const ArrayLayout& layout, const Expected& expected,
                            std::uint64_t heldBytesPerValue, const std::function<float*(std::size_t)>& allocate) const {
  float* values = nullptr;
  ByteSink sink;
  sink.allocate = [&](std::uint64_t bytes) {
    values = allocate(static_cast<std::size_t>(bytes / scalarSize(layout.type)));
    // Float32 is what vrf holds: the decoded bytes are the final values.
    if (layout.type != ScalarType::Float32 || bytes == 0) return std::span<std::uint8_t>();
    return std::span<std::uint8_t>(reinterpret_cast<std::uint8_t*>(values), static_cast<std::size_t>(bytes));
  };
  sink.convert = [&](std::uint64_t firstByte, std::span<const std::uint8_t> bytes) {
    visitType(layout.type, [&](auto tag) {
      using T = decltype(tag);
      float* out = values + firstByte / sizeof(T);
      for (std::size_t i = 0; i < bytes.size() / sizeof(T); ++i) {
        T value;
        std::memcpy(&value, bytes.data() + i * sizeof(T), sizeof(T));
        out[i] = static_cast<float>(value);
      }
    });
  };
  decodeArray(node, layout, expected, heldBytesPerValue, sink);
}

/// The character data of an element; ParaView puts <InformationKey> children before it.
/// Returns a view of the document's text when there is one run of it (the usual case, and a
/// large one for inline binary), else the runs joined in `storage`.
std::string_view VtkXmlFile::textOf(pugi::xml_node node, std::string& storage) {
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

std::vector<std::int64_t> VtkXmlFile::readIntegers(pugi::xml_node node, const Expected& expected) const {
  RawArray array = readArray(node, expected, sizeof(std::int64_t));
  if (array.components != 1) fail(node, "NumberOfComponents must be 1, not " + std::to_string(array.components));
  try {
    return toInt64(array);
  } catch (const DecodeError& error) {
    fail(node, error.what());
  }
}

pugi::xml_node VtkXmlFile::namedArray(pugi::xml_node parent, const char* name) const {
  for (pugi::xml_node array : parent.children("DataArray"))
    if (std::string_view(array.attribute("Name").value()) == name) return array;
  fail(parent, std::string("missing DataArray \"") + name + "\"");
}


void VtkXmlFile::readFields(pugi::xml_node data, const Expected& expected, bool pointData, mesh::FieldSet& fields,
                            std::vector<std::int64_t>* globalNodeIds) const {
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
    // An array of a type vrf does not read (VTK's Bit and String arrays, ...) is passed over:
    // it must not stop a load for an array nobody asked for (mesh/skipped_array.h).
    if (const pugi::xml_attribute type = node.attribute("type"); type && !parseXmlScalarType(type.value())) {
      skipped_.push_back({name, pointData, type.value()});
      continue;
    }
    const ArrayLayout layout = arrayLayout(node);
    if (!(pointData && name == "GlobalNodeIds" && !isFloating(layout.type))) {
      mesh::DataArray field;
      field.name = name;
      field.components = static_cast<int>(layout.components);
      field.sourceType = layout.type;
      readFloats(node, layout, expected, sizeof(float), [&](std::size_t count) {
        resizeInHugePagesTouchedInParallel(field.values, count);
        return field.values.data();
      });
      fields.add(std::move(field));
      continue;
    }
    RawArray array = readArray(node, expected);
    if (array.components != 1) fail(node, "NumberOfComponents must be 1, not " + std::to_string(array.components));
    try {
      std::vector<std::int64_t> ids = toInt64(array);
      if (globalNodeIds) *globalNodeIds = std::move(ids);
    } catch (const DecodeError& error) {
      fail(node, error.what());
    }
  }
}

std::vector<mesh::SkippedArray> VtkXmlFile::takeSkippedArrays() const {
  std::vector<mesh::SkippedArray> taken = std::move(skipped_);
  skipped_.clear();
  return taken;
}

}  // namespace vrf::io::xml
