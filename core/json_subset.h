#pragma once
// A strict reader for the small JSON subset weight-file headers use: objects, arrays,
// strings (all JSON escapes, \uXXXX with surrogate pairs, decoded to UTF-8) and
// non-negative integers that fit in uint64 (no sign, fraction, exponent or leading zero).
// Everything else -- true/false/null, negative or fractional numbers, duplicate keys in an
// object, raw control characters or invalid UTF-8 in strings, lone surrogates, trailing
// commas, nesting deeper than kJsonMaxDepth, arrays longer than kJsonMaxArrayItems, anything but
// whitespace after the top-level value -- is rejected with an InitError:
//
//   "<context>: header byte <i> (file byte <i + file_offset>): <what>"
//
// where i is the byte offset inside `text` (the parenthesis is left out when file_offset is
// 0). Init-time only (it allocates the tree).
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gendp {

inline constexpr int kJsonMaxDepth = 16;
// Arrays in these headers are shapes and offset pairs; the cap keeps a hostile header from
// turning a few bytes per element into a large tree.
inline constexpr std::size_t kJsonMaxArrayItems = 64;

struct JsonMember;

struct JsonValue {
  enum class Kind : std::uint8_t { kObject, kArray, kString, kInteger };
  Kind kind = Kind::kObject;
  std::size_t offset = 0;           // byte offset of the value's first character in the text
  std::string string;               // kString
  std::uint64_t integer = 0;        // kInteger
  std::vector<JsonValue> items;     // kArray
  std::vector<JsonMember> members;  // kObject, in text order, keys unique
};

struct JsonMember {
  std::string key;
  std::size_t key_offset = 0;
  JsonValue value;
};

// "object", "array", "string", "integer".
const char* json_kind_name(JsonValue::Kind kind);

// Parses exactly one value followed only by JSON whitespace. `context` prefixes every
// error message (e.g. "safetensors 'w.safetensors'"); file_offset is where text starts in
// its file, for the messages.
JsonValue parse_json_subset(std::string_view text, const std::string& context,
                            std::size_t file_offset = 0);

// s in double quotes for an error message: control characters, '"', '\\' and bytes >= 0x7f
// escaped (\xNN), cut to 120 bytes with "..." so a hostile name cannot flood a log.
std::string quoted_for_message(std::string_view s);

// Whether s is well-formed UTF-8 (no overlong forms, surrogates or code points > U+10FFFF).
bool is_valid_utf8(std::string_view s);

}  // namespace gendp
