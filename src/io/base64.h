#pragma once
/// \file Internal to the io module: streaming base64 decoding for VTK XML binary data.
///
/// VTK writes a compressed array's header and its data as two separately padded base64 chunks,
/// an uncompressed array's header and data as one chunk, and other writers differ. The decoder
/// therefore reads quads one at a time and lets a padded quad end a chunk without ending the
/// stream, so every layout decodes to the same byte sequence.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string_view>

namespace vrf::io::detail {

/// Thrown by the internal decoders; the reader turns it into an InputError naming the array.
class DecodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Decodes base64 text on demand. Whitespace between characters is skipped.
class Base64Decoder {
 public:
  /// Decodes `text`, which must outlive the decoder.
  explicit Base64Decoder(std::string_view text) : text_(text) {}

  /// Fills `out` with the next out.size() decoded bytes; throws DecodeError on a bad character,
  /// misplaced padding, or if the text ends first.
  void read(std::span<std::uint8_t> out);

  /// An upper bound on the bytes still decodable (3 per 4 remaining characters, rounded up), so
  /// callers can reject a declared size before allocating for it.
  std::size_t maxRemainingBytes() const;

 private:
  /// Decodes the next quad into pending_; false at the end of the text.
  bool decodeQuad();

  std::string_view text_;
  std::size_t position_ = 0;
  std::uint8_t pending_[3] = {0, 0, 0};
  std::size_t pendingBegin_ = 0;
  std::size_t pendingEnd_ = 0;
};

}  // namespace vrf::io::detail
