#include "vrf/json/strict_parser.h"

#include <cstdio>
#include <iterator>
#include <map>
#include <vector>

#include "vrf/core/error.h"

namespace vrf::json {
namespace {

/// A character iterator that counts how far the parser has read: nlohmann's SAX interface gives
/// no positions, and the count at a key() event is just past the key's closing quote.
class CountingIterator {
 public:
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  CountingIterator(const char* at, std::size_t* consumed) : at_(at), consumed_(consumed) {}
  reference operator*() const { return *at_; }
  CountingIterator& operator++() {
    ++at_;
    ++*consumed_;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const CountingIterator& other) const { return at_ == other.at_; }
  bool operator!=(const CountingIterator& other) const { return at_ != other.at_; }

 private:
  const char* at_;
  std::size_t* consumed_;
};

/// Builds the document from SAX events, refusing what parseStrict refuses as it goes.
class StrictBuilder {
 public:
  StrictBuilder(std::string_view text, std::string_view source, const std::size_t& consumed, bool syntaxThrows)
      : text_(text), source_(source), consumed_(consumed), syntaxThrows_(syntaxThrows) {}

  bool null() { return put(Json(nullptr)) != nullptr; }
  bool boolean(bool value) { return put(Json(value)) != nullptr; }
  bool number_integer(Json::number_integer_t value) { return put(Json(value)) != nullptr; }
  bool number_unsigned(Json::number_unsigned_t value) { return put(Json(value)) != nullptr; }
  bool number_float(Json::number_float_t value, const Json::string_t& /*text*/) { return put(Json(value)) != nullptr; }
  bool string(Json::string_t& value) { return put(Json(std::move(value))) != nullptr; }
  bool binary(Json::binary_t& value) { return put(Json(std::move(value))) != nullptr; }

  bool start_object(std::size_t /*elements*/) { return open(Json::object()); }
  bool start_array(std::size_t /*elements*/) { return open(Json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(Json::string_t& key) {
    Frame& frame = frames_.back();
    const std::size_t start = keyStart(consumed_);
    const auto [it, fresh] = frame.keyOffsets.emplace(key, start);
    if (!fresh)
      throwInputError(source_, pathOf(frames_.size(), key),
                      "duplicate key (at " + lineColumn(text_, it->second) + " and at " + lineColumn(text_, start) + ")");
    frame.key = std::move(key);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& lastToken, const nlohmann::detail::exception& error) {
    constexpr int kNumberOverflow = 406;  // nlohmann's out_of_range id for a number beyond double
    if (error.id == kNumberOverflow)
      throwInputError(source_, frames_.empty() ? std::string("value") : pathOf(frames_.size(), frames_.back().key),
                      "number out of range: " + printable(lastToken));
    if (syntaxThrows_) throwInputError(source_, "byte " + std::to_string(position), "invalid JSON");
    syntaxError_ = true;
    return false;
  }

  bool syntaxError() const { return syntaxError_; }
  Json take() { return std::move(root_); }

 private:
  struct Frame {
    Json* container;
    std::string key;                              ///< Objects: the key whose value comes next.
    std::map<std::string, std::size_t> keyOffsets;  ///< Objects: where each key started.
  };

  /// Stores `value` where the document is at, returning where it went.
  Json* put(Json value) {
    if (frames_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    Json& container = *frames_.back().container;
    if (container.is_object()) return &(container[frames_.back().key] = std::move(value));
    container.push_back(std::move(value));
    return &container.back();
  }

  bool open(Json empty) {
    if (frames_.size() >= static_cast<std::size_t>(kMaxNestingDepth))
      throwInputError(source_, lineColumn(text_, consumed_ == 0 ? 0 : consumed_ - 1),
                      "nested deeper than " + std::to_string(kMaxNestingDepth) + " levels");
    Json* where = put(std::move(empty));
    frames_.push_back(Frame{where, {}, {}});
    return true;
  }

  bool close() {
    frames_.pop_back();
    return true;
  }

  /// The dotted path of `key` in the object at depth `depth` (array elements as [i]). Built by
  /// appending: GCC 12 at -O3 reports a false -Wrestrict for "literal" + std::string.
  std::string pathOf(std::size_t depth, const std::string& key) const {
    std::string path;
    const auto addKey = [&path](const std::string& k) {
      if (!path.empty()) path += '.';
      path += printable(k);
    };
    const auto addIndex = [&path](std::size_t index) {
      path += '[';
      path += std::to_string(index);
      path += ']';
    };
    for (std::size_t i = 0; i + 1 < depth; ++i) {
      const Json& container = *frames_[i].container;
      if (container.is_object())
        addKey(frames_[i].key);
      else
        addIndex(container.size() - 1);
    }
    if (depth > 0 && frames_[depth - 1].container->is_array())
      addIndex(frames_[depth - 1].container->size());
    else
      addKey(key);
    return path;
  }

  /// The offset of the opening quote of the key whose closing quote ends at `end`.
  std::size_t keyStart(std::size_t end) const {
    std::size_t i = end >= 2 ? end - 2 : 0;
    while (i > 0) {
      if (text_[i] == '"') {
        std::size_t backslashes = 0;
        while (backslashes < i && text_[i - 1 - backslashes] == '\\') ++backslashes;
        if (backslashes % 2 == 0) return i;
      }
      --i;
    }
    return 0;
  }

  std::string_view text_;
  std::string source_;
  const std::size_t& consumed_;
  bool syntaxThrows_;
  bool syntaxError_ = false;
  Json root_;
  std::vector<Frame> frames_;
};

std::optional<Json> parse(std::string_view text, std::string_view source, bool syntaxThrows) {
  std::size_t consumed = 0;
  StrictBuilder builder(text, source, consumed, syntaxThrows);
  const CountingIterator first(text.data(), &consumed), last(text.data() + text.size(), &consumed);
  if (!Json::sax_parse(first, last, &builder) || builder.syntaxError()) {
    if (syntaxThrows) throwInputError(source, "byte " + std::to_string(consumed), "invalid JSON");
    return std::nullopt;
  }
  return builder.take();
}

}  // namespace

Json parseStrict(std::string_view text, std::string_view source) { return *parse(text, source, true); }

std::optional<Json> parseStrictIfJson(std::string_view text, std::string_view source) {
  return parse(text, source, false);
}

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto code = static_cast<unsigned char>(c);
    if (code < 0x20 || code == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", code);
      out += escaped;
    } else {
      out += c;
    }
  }
  return out;
}

std::size_t firstInvalidUtf8(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const auto lead = static_cast<unsigned char>(text[i]);
    if (lead < 0x80) {
      ++i;
      continue;
    }
    // Unicode's table of well-formed sequences: the lead byte fixes the length and the range of
    // the second byte (which is where overlong forms, surrogates and > U+10FFFF are excluded).
    std::size_t length = 0;
    unsigned char secondLow = 0x80, secondHigh = 0xbf;
    if (lead >= 0xc2 && lead <= 0xdf) {
      length = 2;
    } else if (lead >= 0xe0 && lead <= 0xef) {
      length = 3;
      if (lead == 0xe0) secondLow = 0xa0;
      if (lead == 0xed) secondHigh = 0x9f;
    } else if (lead >= 0xf0 && lead <= 0xf4) {
      length = 4;
      if (lead == 0xf0) secondLow = 0x90;
      if (lead == 0xf4) secondHigh = 0x8f;
    } else {
      return i;
    }
    if (i + length > text.size()) return i;
    for (std::size_t k = 1; k < length; ++k) {
      const auto byte = static_cast<unsigned char>(text[i + k]);
      const unsigned char low = k == 1 ? secondLow : 0x80, high = k == 1 ? secondHigh : 0xbf;
      if (byte < low || byte > high) return i;
    }
    i += length;
  }
  return std::string_view::npos;
}

std::string lineColumn(std::string_view text, std::size_t offset) {
  std::size_t line = 1, column = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace vrf::json
