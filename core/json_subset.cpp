#include "core/json_subset.h"

#include <algorithm>
#include <cstdio>

#include "core/init_error.h"

namespace gendp {

namespace {

// Printable description of the byte at the error position.
std::string describe_byte(std::string_view text, std::size_t i) {
  if (i >= text.size()) return "end of header";
  const auto c = static_cast<unsigned char>(text[i]);
  char buf[32];
  if (c >= 0x20 && c < 0x7f) {
    std::snprintf(buf, sizeof buf, "'%c'", static_cast<char>(c));
  } else {
    std::snprintf(buf, sizeof buf, "byte 0x%02x", c);
  }
  return buf;
}

// Length of the UTF-8 sequence starting at s[i] if it is valid, else 0.
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  if (b0 < 0x80) return 1;
  std::size_t len;
  std::uint32_t cp;
  if (b0 >= 0xc2 && b0 <= 0xdf) {
    len = 2;
    cp = b0 & 0x1fu;
  } else if (b0 >= 0xe0 && b0 <= 0xef) {
    len = 3;
    cp = b0 & 0x0fu;
  } else if (b0 >= 0xf0 && b0 <= 0xf4) {
    len = 4;
    cp = b0 & 0x07u;
  } else {
    return 0;  // continuation byte, overlong lead (0xc0, 0xc1) or > U+10FFFF lead
  }
  if (s.size() - i < len) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xc0u) != 0x80u) return 0;
    cp = (cp << 6) | (b & 0x3fu);
  }
  if ((len == 3 && cp < 0x800) || (len == 4 && (cp < 0x10000 || cp > 0x10ffff))) return 0;
  if (cp >= 0xd800 && cp <= 0xdfff) return 0;  // surrogates are not scalar values
  return len;
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out.push_back(static_cast<char>(cp));
  } else if (cp < 0x800) {
    out.push_back(static_cast<char>(0xc0 | (cp >> 6)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
  } else if (cp < 0x10000) {
    out.push_back(static_cast<char>(0xe0 | (cp >> 12)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3f)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
  } else {
    out.push_back(static_cast<char>(0xf0 | (cp >> 18)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 12) & 0x3f)));
    out.push_back(static_cast<char>(0x80 | ((cp >> 6) & 0x3f)));
    out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
  }
}

class Parser {
 public:
  Parser(std::string_view text, const std::string& context, std::size_t file_offset)
      : text_(text), context_(context), file_offset_(file_offset) {}

  JsonValue parse_document() {
    JsonValue v = parse_value(0);
    skip_whitespace();
    if (pos_ != text_.size())
      fail(pos_, "unexpected " + describe_byte(text_, pos_) + " after the top-level value");
    return v;
  }

 private:
  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    std::string where = ": header byte " + std::to_string(at);
    if (file_offset_ != 0) where += " (file byte " + std::to_string(at + file_offset_) + ")";
    throw InitError(context_ + where + ": " + what);
  }

  void skip_whitespace() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r') break;
      ++pos_;
    }
  }

  void expect_char(char c, const char* what) {
    skip_whitespace();
    if (pos_ >= text_.size() || text_[pos_] != c) {
      fail(pos_, std::string("expected ") + what + ", found " + describe_byte(text_, pos_));
    }
    ++pos_;
  }

  JsonValue parse_value(int depth) {
    skip_whitespace();
    if (pos_ >= text_.size()) fail(pos_, "expected a value, found end of header");
    const char c = text_[pos_];
    if (c == '{' || c == '[') {
      if (depth >= kJsonMaxDepth) {
        fail(pos_, "nesting deeper than " + std::to_string(kJsonMaxDepth) + " levels");
      }
      return c == '{' ? parse_object(depth + 1) : parse_array(depth + 1);
    }
    if (c == '"') {
      JsonValue v;
      v.kind = JsonValue::Kind::kString;
      v.offset = pos_;
      v.string = parse_string();
      return v;
    }
    if (c >= '0' && c <= '9') return parse_integer();
    if (c == '-') fail(pos_, "negative numbers are not supported (only non-negative integers)");
    if (c == 't' || c == 'f' || c == 'n') {
      fail(pos_, "true/false/null are not supported (only objects, arrays, strings, integers)");
    }
    fail(pos_, "expected a value, found " + describe_byte(text_, pos_));
  }

  JsonValue parse_object(int depth) {
    JsonValue v;
    v.kind = JsonValue::Kind::kObject;
    v.offset = pos_;
    ++pos_;  // '{'
    skip_whitespace();
    if (pos_ < text_.size() && text_[pos_] == '}') {
      ++pos_;
      return v;
    }
    for (;;) {
      skip_whitespace();
      if (pos_ >= text_.size() || text_[pos_] != '"') {
        fail(pos_, "expected a string key, found " + describe_byte(text_, pos_));
      }
      JsonMember m;
      m.key_offset = pos_;
      m.key = parse_string();
      expect_char(':', "':' after a key");
      m.value = parse_value(depth);
      v.members.push_back(std::move(m));
      skip_whitespace();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      expect_char('}', "',' or '}' in an object");
      check_unique_keys(v);
      return v;
    }
  }

  // O(n log n), so headers with many thousands of tensors stay cheap.
  void check_unique_keys(const JsonValue& v) const {
    if (v.members.size() < 2) return;
    std::vector<std::size_t> order(v.members.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      const int c = v.members[a].key.compare(v.members[b].key);
      return c != 0 ? c < 0 : a < b;
    });
    for (std::size_t k = 1; k < order.size(); ++k) {
      const JsonMember& first = v.members[order[k - 1]];
      const JsonMember& again = v.members[order[k]];
      if (first.key == again.key) {
        fail(again.key_offset, "duplicate key " + quoted_for_message(again.key) +
                                   " (first at header byte " + std::to_string(first.key_offset) +
                                   ")");
      }
    }
  }

  JsonValue parse_array(int depth) {
    JsonValue v;
    v.kind = JsonValue::Kind::kArray;
    v.offset = pos_;
    ++pos_;  // '['
    skip_whitespace();
    if (pos_ < text_.size() && text_[pos_] == ']') {
      ++pos_;
      return v;
    }
    for (;;) {
      if (v.items.size() == kJsonMaxArrayItems) {
        fail(pos_, "array longer than " + std::to_string(kJsonMaxArrayItems) + " elements");
      }
      v.items.push_back(parse_value(depth));
      skip_whitespace();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      expect_char(']', "',' or ']' in an array");
      return v;
    }
  }

  JsonValue parse_integer() {
    JsonValue v;
    v.kind = JsonValue::Kind::kInteger;
    v.offset = pos_;
    if (text_[pos_] == '0' && pos_ + 1 < text_.size() && text_[pos_ + 1] >= '0' &&
        text_[pos_ + 1] <= '9') {
      fail(pos_, "integer with a leading zero");
    }
    std::uint64_t value = 0;
    while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
      const auto digit = static_cast<std::uint64_t>(text_[pos_] - '0');
      if (value > (UINT64_MAX - digit) / 10) fail(v.offset, "integer does not fit in 64 bits");
      value = value * 10 + digit;
      ++pos_;
    }
    if (pos_ < text_.size() && (text_[pos_] == '.' || text_[pos_] == 'e' || text_[pos_] == 'E')) {
      fail(v.offset, "fractions and exponents are not supported (only non-negative integers)");
    }
    v.integer = value;
    return v;
  }

  unsigned parse_hex4(std::size_t at) {
    if (text_.size() - at < 4) fail(at, "truncated \\u escape");
    unsigned value = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = text_[at + k];
      unsigned d;
      if (c >= '0' && c <= '9') {
        d = static_cast<unsigned>(c - '0');
      } else if (c >= 'a' && c <= 'f') {
        d = static_cast<unsigned>(c - 'a' + 10);
      } else if (c >= 'A' && c <= 'F') {
        d = static_cast<unsigned>(c - 'A' + 10);
      } else {
        fail(at + k, "bad hex digit " + describe_byte(text_, at + k) + " in \\u escape");
      }
      value = value * 16 + d;
    }
    return value;
  }

  std::string parse_string() {
    const std::size_t start = pos_;
    ++pos_;  // opening quote
    std::string out;
    for (;;) {
      if (pos_ >= text_.size()) fail(start, "unterminated string");
      const auto c = static_cast<unsigned char>(text_[pos_]);
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (c < 0x20)
        fail(pos_, "raw control character " + describe_byte(text_, pos_) + " in string");
      if (c == '\\') {
        if (pos_ + 1 >= text_.size()) fail(pos_, "unterminated escape");
        const char e = text_[pos_ + 1];
        switch (e) {
          case '"':
            out.push_back('"');
            break;
          case '\\':
            out.push_back('\\');
            break;
          case '/':
            out.push_back('/');
            break;
          case 'b':
            out.push_back('\b');
            break;
          case 'f':
            out.push_back('\f');
            break;
          case 'n':
            out.push_back('\n');
            break;
          case 'r':
            out.push_back('\r');
            break;
          case 't':
            out.push_back('\t');
            break;
          case 'u': {
            const std::size_t esc = pos_;
            std::uint32_t cp = parse_hex4(pos_ + 2);
            pos_ += 6;
            if (cp >= 0xdc00 && cp <= 0xdfff) fail(esc, "lone low surrogate in \\u escape");
            if (cp >= 0xd800 && cp <= 0xdbff) {
              if (text_.size() - pos_ < 2 || text_[pos_] != '\\' || text_[pos_ + 1] != 'u') {
                fail(esc, "high surrogate not followed by a \\u low surrogate");
              }
              const std::uint32_t lo = parse_hex4(pos_ + 2);
              if (lo < 0xdc00 || lo > 0xdfff)
                fail(pos_, "high surrogate followed by a non-low surrogate");
              pos_ += 6;
              cp = 0x10000 + ((cp - 0xd800) << 10) + (lo - 0xdc00);
            }
            append_utf8(out, cp);
            continue;
          }
          default:
            fail(pos_, "unknown escape \\" + describe_byte(text_, pos_ + 1));
        }
        pos_ += 2;
        continue;
      }
      const std::size_t len = utf8_sequence_length(text_, pos_);
      if (len == 0) fail(pos_, "invalid UTF-8 (" + describe_byte(text_, pos_) + ") in string");
      out.append(text_.substr(pos_, len));
      pos_ += len;
    }
  }

  std::string_view text_;
  const std::string& context_;
  std::size_t file_offset_;
  std::size_t pos_ = 0;
};

}  // namespace

const char* json_kind_name(JsonValue::Kind kind) {
  switch (kind) {
    case JsonValue::Kind::kObject:
      return "object";
    case JsonValue::Kind::kArray:
      return "array";
    case JsonValue::Kind::kString:
      return "string";
    case JsonValue::Kind::kInteger:
      return "integer";
  }
  return "?";
}

JsonValue parse_json_subset(std::string_view text, const std::string& context,
                            std::size_t file_offset) {
  return Parser(text, context, file_offset).parse_document();
}

std::string quoted_for_message(std::string_view s) {
  constexpr std::size_t kMax = 120;
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c >= 0x7f || c == '"' || c == '\\') {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out.push_back(static_cast<char>(c));
    }
  }
  if (s.size() > kMax) out += "...";
  out += "\"";
  return out;
}

bool is_valid_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t len = utf8_sequence_length(s, i);
    if (len == 0) return false;
    i += len;
  }
  return true;
}

}  // namespace gendp
