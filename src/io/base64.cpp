#include "base64.h"

#include <array>
#include <string>

namespace vrf::io::detail {
namespace {

constexpr std::uint8_t kInvalid = 0xff;
constexpr std::uint8_t kPad = 0xfe;

constexpr std::array<std::uint8_t, 256> makeTable() {
  std::array<std::uint8_t, 256> table{};
  for (auto& entry : table) entry = kInvalid;
  constexpr std::string_view alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  for (std::size_t i = 0; i < alphabet.size(); ++i)
    table[static_cast<unsigned char>(alphabet[i])] = static_cast<std::uint8_t>(i);
  table[static_cast<unsigned char>('=')] = kPad;
  return table;
}

constexpr std::array<std::uint8_t, 256> kTable = makeTable();

bool isSpace(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\f' || c == '\v'; }

std::string describe(char c) {
  const auto code = static_cast<unsigned char>(c);
  if (code >= 0x21 && code < 0x7f) return "'" + std::string(1, c) + "'";
  return "byte " + std::to_string(code);
}

}  // namespace

bool Base64Decoder::decodeQuad() {
  std::array<std::uint8_t, 4> sextets{};
  std::size_t count = 0;
  std::size_t padding = 0;
  while (count < 4 && position_ < text_.size()) {
    const char c = text_[position_++];
    if (isSpace(c)) continue;
    const std::uint8_t value = kTable[static_cast<unsigned char>(c)];
    if (value == kInvalid)
      throw DecodeError("invalid base64 character " + describe(c) + " at character " + std::to_string(position_ - 1));
    if (value == kPad) {
      if (count < 2) throw DecodeError("misplaced base64 padding at character " + std::to_string(position_ - 1));
      ++padding;
    } else if (padding > 0) {
      throw DecodeError("base64 data after padding at character " + std::to_string(position_ - 1));
    }
    sextets[count++] = value == kPad ? 0 : value;
  }
  if (count == 0) return false;
  if (count == 1) throw DecodeError("base64 text ends inside a group of 4 characters");
  // A final group without its '=' padding (some writers omit it) still carries count-1 bytes.
  const std::size_t bytes = (count == 4 ? 3 : count - 1) - padding;
  const std::uint32_t bits = (std::uint32_t{sextets[0]} << 18) | (std::uint32_t{sextets[1]} << 12) |
                             (std::uint32_t{sextets[2]} << 6) | std::uint32_t{sextets[3]};
  pending_[0] = static_cast<std::uint8_t>(bits >> 16);
  pending_[1] = static_cast<std::uint8_t>(bits >> 8);
  pending_[2] = static_cast<std::uint8_t>(bits);
  pendingBegin_ = 0;
  pendingEnd_ = bytes;
  return true;
}

void Base64Decoder::read(std::span<std::uint8_t> out) {
  std::size_t written = 0;
  while (written < out.size()) {
    if (pendingBegin_ == pendingEnd_ && !decodeQuad())
      throw DecodeError("base64 data ends after " + std::to_string(written) + " of " + std::to_string(out.size()) +
                        " expected bytes");
    while (pendingBegin_ < pendingEnd_ && written < out.size()) out[written++] = pending_[pendingBegin_++];
  }
}

std::size_t Base64Decoder::maxRemainingBytes() const {
  const std::size_t chars = text_.size() - position_;
  return (pendingEnd_ - pendingBegin_) + (chars / 4 + 1) * 3;
}

}  // namespace vrf::io::detail
