#pragma once
/// \file The one strict JSON parser of vrf's input files (scenes, `--set` values, camera files).
/// On top of JSON syntax it refuses, while parsing (so no deep recursion ever runs on hostile
/// input): nesting deeper than kMaxNestingDepth, a key given twice in one object (naming both
/// places) and numbers outside the range of a double. Every refusal is an InputError
/// "<source>: <place>: <what>".

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace vrf::json {

using Json = nlohmann::json;

/// Deepest nesting of objects and arrays accepted. vrf's schemas need 4; 64 leaves room for any
/// hand-written file while keeping every later walk over the document shallow.
inline constexpr int kMaxNestingDepth = 64;

/// Parses `text` as one JSON value. InputError for invalid syntax ("byte N: invalid JSON"), a
/// number out of range, nesting deeper than kMaxNestingDepth or a duplicate key.
Json parseStrict(std::string_view text, std::string_view source);

/// As parseStrict, but text that is not JSON syntax gives nullopt instead of an error (for
/// `--set key=value`, where a bare word is a string). Depth, duplicates and range still throw.
std::optional<Json> parseStrictIfJson(std::string_view text, std::string_view source);

/// `text` with control characters (NUL included) written as \uXXXX, so that a message quoting
/// user input stays one printable line.
std::string printable(std::string_view text);

/// Offset of the first byte of `text` that does not begin or continue a well-formed UTF-8
/// sequence (overlong forms, surrogates and code points above U+10FFFF included), or npos if
/// all of it is UTF-8. JSON text is UTF-8; a string built outside the parser (a `--set`
/// argument) is checked with this before it enters a document that is later serialised.
std::size_t firstInvalidUtf8(std::string_view text);

/// "line L, column C" of byte `offset` in `text` (both counted from 1).
std::string lineColumn(std::string_view text, std::size_t offset);

}  // namespace vrf::json
