#pragma once
// safetensors weight files (the HuggingFace format), read and written without any
// third-party dependency.
//
// Layout: an 8-byte little-endian uint64 N, then N bytes of UTF-8 JSON (an object mapping
// tensor name -> {"dtype", "shape", "data_offsets": [begin, end]}, plus an optional
// "__metadata__" object of string -> string), then the data buffer. Offsets are relative to
// the start of the buffer (file byte 8 + N).
//
// The reader is strict and never reads outside the bytes it is given. A file is accepted
// only if: it holds at least 8 bytes; 2 <= N <= kSafetensorsMaxHeaderBytes and N fits in
// the file; the header starts with '{' and is one JSON object (json_subset.h: objects,
// arrays, strings, non-negative integers; trailing whitespace, e.g. the spaces writers pad
// with, allowed); every tensor entry is an object with exactly the keys dtype, shape and
// data_offsets; dtype is a known name; shape is an array of integers <= INT64_MAX whose
// product times the dtype size fits in uint64; data_offsets is [begin, end] with
// begin <= end <= buffer size and end - begin == numel · dtype size; names are non-empty,
// unique, valid UTF-8 without control characters (U+0000-U+001F, U+007F-U+009F) and not
// "__metadata__"; metadata values are strings; and the tensors, ordered by offset, tile the
// buffer exactly -- no overlap, no hole, no trailing byte (the order of entries in the JSON
// does not matter). Zero-element tensors (begin == end) are allowed anywhere.
//
// Every failure is an InitError whose message starts with "safetensors '<path>': " and
// names what is at fault, e.g.
//   safetensors 'w.st': header byte 37 (file byte 45): expected ':' after a key, found ','
//   safetensors 'w.st': tensor "enc.w": data_offsets [0, 96) hold 96 B but F32 [4, 4]
//     needs 64 B
//   safetensors 'w.st': tensor "enc.w": expected F32 [4, 4], file has F16 [4, 4]
// ("header byte i" counts from the start of the JSON, which is file byte i + 8).
//
// Use at init: SafetensorsFile::read(path) (owns the bytes), or peek(path) to learn the
// size, reserve that much caller memory (e.g. a persistent arena buffer) and
// read(path, storage); then expect()/check_exact_names() and to_f32() into destination
// spans. to_f32 and data() allocate nothing.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace gendp {

inline constexpr std::uint64_t kSafetensorsMaxHeaderBytes = 100'000'000;  // as the reference

enum class Dtype : std::uint8_t {
  kF64,
  kF32,
  kF16,
  kBF16,
  kI64,
  kI32,
  kI16,
  kI8,
  kU64,
  kU32,
  kU16,
  kU8,
  kBool,
};

// "F32", "BF16", "BOOL", ...
const char* dtype_name(Dtype dtype);
// Bytes per element (BOOL: 1).
std::size_t dtype_size(Dtype dtype);
// Parses a dtype name; false if unknown.
bool dtype_from_name(std::string_view name, Dtype& out);
// F64, F32, F16 or BF16.
bool dtype_is_float(Dtype dtype);

struct TensorInfo {
  std::string name;
  Dtype dtype = Dtype::kF32;
  std::vector<std::int64_t> shape;  // empty: a scalar (one element)
  std::uint64_t begin = 0;          // byte offsets into the data buffer, [begin, end)
  std::uint64_t end = 0;

  std::uint64_t numel() const;  // product of shape (1 for a scalar)
  std::uint64_t bytes() const { return end - begin; }
};

// "F32 [2, 3]"
std::string describe_tensor_type(Dtype dtype, std::span<const std::int64_t> shape);

// What peek() learns from the first 8 bytes and the file size.
struct SafetensorsPeek {
  std::uint64_t file_bytes = 0;    // what read(path, storage) needs
  std::uint64_t header_bytes = 0;  // N
  std::uint64_t data_bytes = 0;    // file_bytes - 8 - N
};

class SafetensorsFile {
 public:
  // Reads the length field and the file size; validates N against the file and the cap.
  static SafetensorsPeek peek(const std::string& path);
  // Reads the whole file once into memory the object owns, then parses it.
  static SafetensorsFile read(const std::string& path);
  // Reads the whole file into caller memory (storage.size() >= peek(path).file_bytes); the
  // object then refers to storage, which must outlive it.
  static SafetensorsFile read(const std::string& path, std::span<std::byte> storage);
  // Parses bytes already in memory (they must outlive the object); `path` is used in
  // messages only.
  static SafetensorsFile parse(std::string path, std::span<const std::byte> bytes);

  SafetensorsFile(SafetensorsFile&&) noexcept = default;
  SafetensorsFile& operator=(SafetensorsFile&&) noexcept = default;
  SafetensorsFile(const SafetensorsFile&) = delete;
  SafetensorsFile& operator=(const SafetensorsFile&) = delete;

  const std::string& path() const { return path_; }
  std::uint64_t header_bytes() const { return header_bytes_; }
  // The data buffer (file bytes 8 + N to the end).
  std::span<const std::byte> buffer() const { return buffer_; }
  // Every tensor, sorted by name.
  const std::vector<TensorInfo>& tensors() const { return tensors_; }
  const std::map<std::string, std::string, std::less<>>& metadata() const { return metadata_; }

  // nullptr if there is no such tensor.
  const TensorInfo* find(std::string_view name) const;
  // The tensor, or InitError naming the file and tensor: missing, wrong dtype or wrong shape
  // ("expected F32 [4, 4], file has F16 [4, 2]").
  const TensorInfo& expect(std::string_view name, Dtype dtype,
                           std::span<const std::int64_t> shape) const;
  const TensorInfo& expect(std::string_view name, Dtype dtype,
                           std::initializer_list<std::int64_t> shape) const {
    return expect(name, dtype, std::span<const std::int64_t>(shape.begin(), shape.size()));
  }
  // As expect() with any float dtype (F64, F32, F16, BF16): what to_f32() can load.
  const TensorInfo& expect_float(std::string_view name, std::span<const std::int64_t> shape) const;
  const TensorInfo& expect_float(std::string_view name,
                                 std::initializer_list<std::int64_t> shape) const {
    return expect_float(name, std::span<const std::int64_t>(shape.begin(), shape.size()));
  }
  // InitError unless the file's tensor names are exactly `names`, listing every missing and
  // every unexpected name (duplicates in `names` count once).
  void check_exact_names(std::span<const std::string> names) const;
  void check_exact_names(std::initializer_list<std::string_view> names) const;

  // The tensor's raw little-endian bytes (any alignment).
  std::span<const std::byte> data(const TensorInfo& t) const {
    return buffer_.subspan(static_cast<std::size_t>(t.begin), static_cast<std::size_t>(t.bytes()));
  }
  // Converts a float tensor (F32 copy, F16/BF16 exact, F64 rounded to nearest even) into
  // dst, which must hold exactly numel floats. InitError (naming file and tensor) for a
  // non-float dtype or a size mismatch; allocates nothing otherwise.
  void to_f32(const TensorInfo& t, std::span<float> dst) const;
  // expect_float(name, shape) then to_f32.
  void load_f32(std::string_view name, std::initializer_list<std::int64_t> shape,
                std::span<float> dst) const;

 private:
  SafetensorsFile() = default;
  void parse_header();
  [[noreturn]] void fail(const std::string& what) const;

  std::string path_;
  std::vector<std::byte> owned_;      // empty when the bytes belong to the caller
  std::span<const std::byte> bytes_;  // the whole file
  std::span<const std::byte> buffer_;
  std::uint64_t header_bytes_ = 0;
  std::vector<TensorInfo> tensors_;
  std::map<std::string, std::string, std::less<>> metadata_;
};

// One tensor to write: `bytes` are its little-endian elements, numel · dtype size of them.
struct TensorToWrite {
  std::string name;
  Dtype dtype = Dtype::kF32;
  std::vector<std::int64_t> shape;
  std::span<const std::byte> bytes;
};

// A spec-conformant file image: header keys "__metadata__" (if any) then tensors sorted by
// name, data in that order with no gaps, header padded with spaces so 8 + N is a multiple
// of 8. InitError (naming `path` and the tensor) for a bad name, a duplicate, a negative
// shape or a byte count that does not match.
std::vector<std::byte> serialize_safetensors(
    const std::string& path, std::span<const TensorToWrite> tensors,
    const std::map<std::string, std::string, std::less<>>& metadata = {});
// Writes serialize_safetensors(...) to `path` (through path + ".tmp" and a rename).
void write_safetensors(const std::string& path, std::span<const TensorToWrite> tensors,
                       const std::map<std::string, std::string, std::less<>>& metadata = {});

}  // namespace gendp
