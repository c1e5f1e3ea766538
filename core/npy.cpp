#include "core/npy.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/init_error.h"

namespace gendp {
namespace {

static_assert(std::endian::native == std::endian::little, "npy I/O assumes a little-endian host");

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicLen = 6;

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw InitError("npy '" + name + "': " + what);
}

// A cursor over the header dict literal.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& name) : s_(text), name_(name) {}

  void ws() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\t')) ++i_;
  }
  bool peek(char c) {
    ws();
    return i_ < s_.size() && s_[i_] == c;
  }
  void expect(char c, const char* what) {
    ws();
    if (i_ >= s_.size() || s_[i_] != c) {
      fail(name_, std::string("header byte ") + std::to_string(i_) + ": expected '" + c + "' " +
                      what +
                      (i_ < s_.size() ? std::string(", found '") + s_[i_] + "'"
                                      : std::string(", found the end")));
    }
    ++i_;
  }
  std::string string_literal() {
    ws();
    if (i_ >= s_.size() || (s_[i_] != '\'' && s_[i_] != '"')) {
      fail(name_, "header byte " + std::to_string(i_) + ": expected a quoted string");
    }
    const char q = s_[i_++];
    const std::size_t start = i_;
    while (i_ < s_.size() && s_[i_] != q) {
      if (s_[i_] == '\\' || static_cast<unsigned char>(s_[i_]) < 0x20) {
        fail(name_, "header byte " + std::to_string(i_) + ": unsupported character in a string");
      }
      ++i_;
    }
    if (i_ >= s_.size()) fail(name_, "header: unterminated string");
    return std::string(s_.substr(start, i_++ - start));
  }
  bool boolean() {
    ws();
    if (s_.substr(i_, 4) == "True") {
      i_ += 4;
      return true;
    }
    if (s_.substr(i_, 5) == "False") {
      i_ += 5;
      return false;
    }
    fail(name_, "header byte " + std::to_string(i_) + ": 'fortran_order' must be True or False");
  }
  std::vector<std::int64_t> tuple() {
    expect('(', "to open 'shape'");
    std::vector<std::int64_t> dims;
    while (!peek(')')) {
      ws();
      if (i_ >= s_.size() || s_[i_] < '0' || s_[i_] > '9') {
        fail(name_, "header byte " + std::to_string(i_) +
                        ": 'shape' entries must be non-negative integers");
      }
      std::int64_t v = 0;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') {
        if (v > (INT64_MAX - 9) / 10) fail(name_, "header: a 'shape' entry is too large");
        v = v * 10 + (s_[i_++] - '0');
      }
      // NumPy may write "3L" in Python 2 files.
      if (i_ < s_.size() && s_[i_] == 'L') ++i_;
      dims.push_back(v);
      if (dims.size() > 32) fail(name_, "header: 'shape' has more than 32 dimensions");
      if (peek(',')) {
        ++i_;
      } else if (!peek(')')) {
        expect(',', "or ')' in 'shape'");
      }
    }
    expect(')', "to close 'shape'");
    return dims;
  }
  std::size_t pos() const { return i_; }
  bool at_end() {
    ws();
    return i_ >= s_.size();
  }

 private:
  std::string_view s_;
  const std::string& name_;
  std::size_t i_ = 0;
};

std::string shape_text(const std::vector<std::int64_t>& shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    s += std::to_string(shape[i]);
    if (shape.size() == 1 || i + 1 < shape.size()) s += shape.size() == 1 ? "," : ", ";
  }
  return s + ")";
}

}  // namespace

NpyArray parse_npy_f32(std::span<const std::byte> bytes, const std::string& name) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < kMagicLen + 2 || std::memcmp(b, kMagic, kMagicLen) != 0) {
    fail(name, "not a .npy file (missing the \\x93NUMPY magic)");
  }
  const int major = b[6], minor = b[7];
  if (!((major == 1 || major == 2 || major == 3) && minor == 0)) {
    fail(name, "unsupported .npy version " + std::to_string(major) + "." + std::to_string(minor));
  }
  const std::size_t len_bytes = major == 1 ? 2 : 4;
  if (bytes.size() < 8 + len_bytes) fail(name, "truncated in the header length");
  std::uint64_t hlen = 0;
  for (std::size_t k = 0; k < len_bytes; ++k)
    hlen |= static_cast<std::uint64_t>(b[8 + k]) << (8 * k);
  const std::size_t start = 8 + len_bytes;
  if (hlen > bytes.size() - start) {
    fail(name, "truncated: header length " + std::to_string(hlen) + " exceeds the file (" +
                   std::to_string(bytes.size()) + " bytes)");
  }
  std::string_view header(reinterpret_cast<const char*>(b + start), hlen);
  if (header.empty() || header.back() != '\n') fail(name, "header does not end with a newline");
  for (char c : header) {
    if (static_cast<unsigned char>(c) >= 0x80 || c == '\0') fail(name, "header is not ASCII");
  }
  header.remove_suffix(1);
  HeaderParser p(header, name);
  p.expect('{', "to open the header dict");
  std::string descr;
  bool fortran = false, have_descr = false, have_fortran = false, have_shape = false;
  std::vector<std::int64_t> shape;
  while (!p.peek('}')) {
    const std::string key = p.string_literal();
    p.expect(':', "after a key");
    if (key == "descr") {
      if (have_descr) fail(name, "header repeats 'descr'");
      descr = p.string_literal();
      have_descr = true;
    } else if (key == "fortran_order") {
      if (have_fortran) fail(name, "header repeats 'fortran_order'");
      fortran = p.boolean();
      have_fortran = true;
    } else if (key == "shape") {
      if (have_shape) fail(name, "header repeats 'shape'");
      shape = p.tuple();
      have_shape = true;
    } else {
      fail(name, "header has an unexpected key '" + key + "'");
    }
    if (p.peek(',')) {
      p.expect(',', "");
    } else if (!p.peek('}')) {
      p.expect(',', "or '}' after a value");
    }
  }
  p.expect('}', "to close the header dict");
  if (!p.at_end()) fail(name, "header has text after the dict");
  if (!have_descr || !have_fortran || !have_shape) {
    fail(name, std::string("header lacks '") +
                   (!have_descr     ? "descr"
                    : !have_fortran ? "fortran_order"
                                    : "shape") +
                   "'");
  }
  if (descr != "<f4") {
    fail(name, "dtype '" + descr + "', expected '<f4' (little-endian float32)");
  }
  if (fortran) fail(name, "array is in Fortran order; only C order is supported");
  std::uint64_t numel = 1;
  for (std::int64_t d : shape) {
    if (d != 0 && numel > (UINT64_MAX / 4) / static_cast<std::uint64_t>(d)) {
      fail(name, "shape " + shape_text(shape) + " is too large");
    }
    numel *= static_cast<std::uint64_t>(d);
  }
  const std::uint64_t have = bytes.size() - start - hlen;
  if (have < numel * 4) {
    fail(name, "truncated: shape " + shape_text(shape) + " needs " + std::to_string(numel * 4) +
                   " data bytes, the file has " + std::to_string(have));
  }
  if (have > numel * 4) {
    fail(name, std::to_string(have - numel * 4) + " trailing bytes after the " +
                   std::to_string(numel * 4) + " data bytes of shape " + shape_text(shape));
  }
  NpyArray a;
  a.shape = std::move(shape);
  a.data.resize(numel);
  if (numel) std::memcpy(a.data.data(), b + start + hlen, numel * 4);
  return a;
}

NpyArray read_npy_f32(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) fail(path, "cannot open the file");
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string s = ss.str();
  return parse_npy_f32(std::as_bytes(std::span<const char>(s.data(), s.size())), path);
}

std::vector<std::byte> encode_npy_f32(std::span<const std::int64_t> shape,
                                      std::span<const float> data) {
  if (shape.size() > 32) throw InitError("npy: more than 32 dimensions to write");
  std::uint64_t numel = 1;
  for (std::int64_t d : shape) {
    if (d < 0) throw InitError("npy: negative dimension in the shape to write");
    numel *= static_cast<std::uint64_t>(d);
  }
  if (numel != data.size()) {
    throw InitError("npy: shape holds " + std::to_string(numel) + " values, data has " +
                    std::to_string(data.size()));
  }
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " +
                       shape_text(std::vector<std::int64_t>(shape.begin(), shape.end())) + ", }";
  const std::size_t prefix = 10;  // version 1.0: <= 32 dimensions always fit its uint16 length
  const std::size_t total = (prefix + header.size() + 1 + 63) / 64 * 64;
  header.append(total - prefix - header.size() - 1, ' ');
  header.push_back('\n');
  std::vector<std::byte> out(total + data.size() * 4);
  auto* o = reinterpret_cast<unsigned char*>(out.data());
  std::memcpy(o, kMagic, kMagicLen);
  o[6] = 1;
  o[7] = 0;
  const std::uint64_t hl = header.size();
  o[8] = static_cast<unsigned char>(hl & 0xff);
  o[9] = static_cast<unsigned char>(hl >> 8);
  std::memcpy(o + prefix, header.data(), header.size());
  if (!data.empty()) std::memcpy(o + total, data.data(), data.size() * 4);
  return out;
}

void write_npy_f32(const std::string& path, std::span<const std::int64_t> shape,
                   std::span<const float> data) {
  const std::vector<std::byte> bytes = encode_npy_f32(shape, data);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw InitError("npy '" + path + "': cannot create the file");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw InitError("npy '" + path + "': write failed");
}

}  // namespace gendp
