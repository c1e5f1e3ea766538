#include "core/safetensors.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include <sys/stat.h>

#include "core/init_error.h"
#include "core/json_subset.h"
#include "kernels/half_float.h"

namespace gendp {

static_assert(std::endian::native == std::endian::little,
              "safetensors is little-endian; a big-endian host needs byte swaps here");

namespace {

struct DtypeEntry {
  Dtype dtype;
  const char* name;
  std::size_t size;
};

constexpr DtypeEntry kDtypes[] = {
    {Dtype::kF64, "F64", 8},   {Dtype::kF32, "F32", 4}, {Dtype::kF16, "F16", 2},
    {Dtype::kBF16, "BF16", 2}, {Dtype::kI64, "I64", 8}, {Dtype::kI32, "I32", 4},
    {Dtype::kI16, "I16", 2},   {Dtype::kI8, "I8", 1},   {Dtype::kU64, "U64", 8},
    {Dtype::kU32, "U32", 4},   {Dtype::kU16, "U16", 2}, {Dtype::kU8, "U8", 1},
    {Dtype::kBool, "BOOL", 1},
};

const DtypeEntry& entry(Dtype d) {
  for (const DtypeEntry& e : kDtypes) {
    if (e.dtype == d) return e;
  }
  return kDtypes[1];  // unreachable for valid enumerators
}

std::string supported_dtypes() {
  std::string s;
  for (const DtypeEntry& e : kDtypes) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

std::string prefix(const std::string& path) {
  return "safetensors '" + path + "': ";
}

std::string tensor_prefix(const std::string& path, std::string_view name) {
  return prefix(path) + "tensor " + quoted_for_message(name) + ": ";
}

// numel · elem_size, false on overflow (or a negative dimension).
bool checked_bytes(std::span<const std::int64_t> shape, std::size_t elem_size, std::uint64_t& numel,
                   std::uint64_t& bytes) {
  std::uint64_t n = 1;
  bool zero = false;
  for (std::int64_t d : shape) {
    if (d < 0) return false;
    if (d == 0) zero = true;
  }
  if (zero) {
    numel = 0;
    bytes = 0;
    return true;
  }
  for (std::int64_t d : shape) {
    if (__builtin_mul_overflow(n, static_cast<std::uint64_t>(d), &n)) return false;
  }
  std::uint64_t b;
  if (__builtin_mul_overflow(n, static_cast<std::uint64_t>(elem_size), &b)) return false;
  numel = n;
  bytes = b;
  return true;
}

// Why a tensor name is not acceptable, or nullptr.
const char* name_problem(std::string_view name) {
  if (name.empty()) return "tensor name is empty";
  if (name == "__metadata__") return "\"__metadata__\" is reserved and cannot name a tensor";
  if (!is_valid_utf8(name)) return "tensor name is not valid UTF-8";
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7f) return "tensor name contains a control character";
    if (c == 0xc2 && i + 1 < name.size()) {  // U+0080 - U+009F (C1 controls)
      const auto c1 = static_cast<unsigned char>(name[i + 1]);
      if (c1 >= 0x80 && c1 <= 0x9f) return "tensor name contains a control character";
    }
  }
  return nullptr;
}

std::uint64_t load_le64(const std::byte* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

FilePtr open_for_read(const std::string& path, std::uint64_t& size) {
  FilePtr f(std::fopen(path.c_str(), "rb"));
  if (!f) throw InitError(prefix(path) + "cannot open: " + std::strerror(errno));
  struct stat st {};
  if (fstat(fileno(f.get()), &st) != 0 || !S_ISREG(st.st_mode)) {
    throw InitError(prefix(path) + "is not a regular file");
  }
  if (std::fseek(f.get(), 0, SEEK_END) != 0) {
    throw InitError(prefix(path) + "cannot seek: " + std::strerror(errno));
  }
  const long end = std::ftell(f.get());
  if (end < 0) throw InitError(prefix(path) + "cannot tell the size: " + std::strerror(errno));
  std::rewind(f.get());
  size = static_cast<std::uint64_t>(end);
  return f;
}

void read_exact(std::FILE* f, const std::string& path, std::byte* dst, std::uint64_t n) {
  if (n == 0) return;
  const std::size_t got = std::fread(dst, 1, static_cast<std::size_t>(n), f);
  if (got != n) {
    throw InitError(prefix(path) + "read " + std::to_string(got) + " of " + std::to_string(n) +
                    " B (the file changed or a read error)");
  }
}

void append_json_string(std::string& out, std::string_view s) {
  out.push_back('"');
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"') {
      out += "\\\"";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out.push_back(ch);
    }
  }
  out.push_back('"');
}

std::string join_names(const std::vector<std::string_view>& names) {
  std::string s = "[";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) s += ", ";
    s += quoted_for_message(names[i]);
  }
  return s + "]";
}

}  // namespace

const char* dtype_name(Dtype dtype) {
  return entry(dtype).name;
}
std::size_t dtype_size(Dtype dtype) {
  return entry(dtype).size;
}
bool dtype_from_name(std::string_view name, Dtype& out) {
  for (const DtypeEntry& e : kDtypes) {
    if (name == e.name) {
      out = e.dtype;
      return true;
    }
  }
  return false;
}
bool dtype_is_float(Dtype dtype) {
  return dtype == Dtype::kF64 || dtype == Dtype::kF32 || dtype == Dtype::kF16 ||
         dtype == Dtype::kBF16;
}

std::uint64_t TensorInfo::numel() const {
  std::uint64_t n = 1;
  for (std::int64_t d : shape) n *= static_cast<std::uint64_t>(d);
  return n;
}

std::string describe_tensor_type(Dtype dtype, std::span<const std::int64_t> shape) {
  std::string s = dtype_name(dtype);
  s += " [";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

// ---------------------------------------------------------------------------- reading

SafetensorsPeek SafetensorsFile::peek(const std::string& path) {
  std::uint64_t size = 0;
  FilePtr f = open_for_read(path, size);
  if (size < 8) {
    throw InitError(prefix(path) + "file is " + std::to_string(size) +
                    " B, shorter than the 8-byte header length field");
  }
  std::byte len[8];
  read_exact(f.get(), path, len, 8);
  const std::uint64_t n = load_le64(len);
  if (n < 2 || n > kSafetensorsMaxHeaderBytes || n > size - 8) {
    throw InitError(prefix(path) + "header length " + std::to_string(n) +
                    " (file byte 0) is below 2 or exceeds the " + std::to_string(size - 8) +
                    " B after the length field or the limit of " +
                    std::to_string(kSafetensorsMaxHeaderBytes) + " B");
  }
  return {size, n, size - 8 - n};
}

SafetensorsFile SafetensorsFile::read(const std::string& path) {
  std::uint64_t size = 0;
  FilePtr f = open_for_read(path, size);
  SafetensorsFile file;
  file.path_ = path;
  file.owned_.resize(static_cast<std::size_t>(size));
  read_exact(f.get(), path, file.owned_.data(), size);
  file.bytes_ = file.owned_;
  file.parse_header();
  return file;
}

SafetensorsFile SafetensorsFile::read(const std::string& path, std::span<std::byte> storage) {
  std::uint64_t size = 0;
  FilePtr f = open_for_read(path, size);
  if (storage.size() < size) {
    throw InitError(prefix(path) + "file is " + std::to_string(size) + " B but the storage holds " +
                    std::to_string(storage.size()) + " B");
  }
  read_exact(f.get(), path, storage.data(), size);
  SafetensorsFile file;
  file.path_ = path;
  file.bytes_ = storage.first(static_cast<std::size_t>(size));
  file.parse_header();
  return file;
}

SafetensorsFile SafetensorsFile::parse(std::string path, std::span<const std::byte> bytes) {
  SafetensorsFile file;
  file.path_ = std::move(path);
  file.bytes_ = bytes;
  file.parse_header();
  return file;
}

void SafetensorsFile::fail(const std::string& what) const {
  throw InitError(prefix(path_) + what);
}

void SafetensorsFile::parse_header() {
  const std::uint64_t size = bytes_.size();
  if (size < 8) {
    fail("file is " + std::to_string(size) + " B, shorter than the 8-byte header length field");
  }
  const std::uint64_t n = load_le64(bytes_.data());
  if (n < 2) {
    fail("header length " + std::to_string(n) +
         " (file byte 0) is below the 2 bytes of the smallest header, '{}'");
  }
  if (n > kSafetensorsMaxHeaderBytes) {
    fail("header length " + std::to_string(n) + " (file byte 0) exceeds the limit of " +
         std::to_string(kSafetensorsMaxHeaderBytes) + " B");
  }
  if (n > size - 8) {  // no n + 8 overflow: size >= 8
    fail("header length " + std::to_string(n) + " (file byte 0) exceeds the " +
         std::to_string(size - 8) + " B after the length field (file is " + std::to_string(size) +
         " B)");
  }
  header_bytes_ = n;
  buffer_ = bytes_.subspan(static_cast<std::size_t>(8 + n));
  const std::string_view text(reinterpret_cast<const char*>(bytes_.data() + 8),
                              static_cast<std::size_t>(n));
  if (text[0] != '{') {
    fail("header byte 0 (file byte 8): the header must start with '{', found byte " +
         std::to_string(static_cast<unsigned char>(text[0])));
  }
  const std::string context = "safetensors '" + path_ + "'";
  const JsonValue root = parse_json_subset(text, context, 8);

  const std::uint64_t buffer_size = buffer_.size();
  const auto at = [](std::size_t header_offset) {
    return " (header byte " + std::to_string(header_offset) + ")";
  };
  tensors_.reserve(root.members.size());
  for (const JsonMember& m : root.members) {
    if (m.key == "__metadata__") {
      if (m.value.kind != JsonValue::Kind::kObject) {
        fail("\"__metadata__\"" + at(m.value.offset) + " must be an object, found " +
             json_kind_name(m.value.kind));
      }
      for (const JsonMember& kv : m.value.members) {
        if (kv.value.kind != JsonValue::Kind::kString) {
          fail("\"__metadata__\" value of " + quoted_for_message(kv.key) + at(kv.value.offset) +
               " must be a string, found " + json_kind_name(kv.value.kind));
        }
        metadata_.emplace(kv.key, kv.value.string);
      }
      continue;
    }
    const std::string tp = "tensor " + quoted_for_message(m.key) + ": ";
    if (const char* problem = name_problem(m.key)) fail(tp + problem + at(m.key_offset));
    if (m.value.kind != JsonValue::Kind::kObject) {
      fail(tp + "entry" + at(m.value.offset) + " must be an object, found " +
           json_kind_name(m.value.kind));
    }
    const JsonValue* dtype = nullptr;
    const JsonValue* shape = nullptr;
    const JsonValue* offsets = nullptr;
    for (const JsonMember& f : m.value.members) {
      if (f.key == "dtype") {
        dtype = &f.value;
      } else if (f.key == "shape") {
        shape = &f.value;
      } else if (f.key == "data_offsets") {
        offsets = &f.value;
      } else {
        fail(tp + "unknown field " + quoted_for_message(f.key) + at(f.key_offset) +
             " (allowed: dtype, shape, data_offsets)");
      }
    }
    if (!dtype) fail(tp + "missing field \"dtype\"" + at(m.value.offset));
    if (!shape) fail(tp + "missing field \"shape\"" + at(m.value.offset));
    if (!offsets) fail(tp + "missing field \"data_offsets\"" + at(m.value.offset));

    TensorInfo t;
    t.name = m.key;
    if (dtype->kind != JsonValue::Kind::kString) {
      fail(tp + "\"dtype\"" + at(dtype->offset) + " must be a string, found " +
           json_kind_name(dtype->kind));
    }
    if (!dtype_from_name(dtype->string, t.dtype)) {
      fail(tp + "unknown dtype " + quoted_for_message(dtype->string) + at(dtype->offset) +
           " (supported: " + supported_dtypes() + ")");
    }
    if (shape->kind != JsonValue::Kind::kArray) {
      fail(tp + "\"shape\"" + at(shape->offset) + " must be an array, found " +
           json_kind_name(shape->kind));
    }
    t.shape.reserve(shape->items.size());
    for (const JsonValue& d : shape->items) {
      if (d.kind != JsonValue::Kind::kInteger) {
        fail(tp + "\"shape\" element" + at(d.offset) + " must be an integer, found " +
             json_kind_name(d.kind));
      }
      if (d.integer > static_cast<std::uint64_t>(INT64_MAX)) {
        fail(tp + "\"shape\" dimension " + std::to_string(d.integer) + at(d.offset) +
             " exceeds INT64_MAX");
      }
      t.shape.push_back(static_cast<std::int64_t>(d.integer));
    }
    std::uint64_t numel = 0;
    std::uint64_t nbytes = 0;
    if (!checked_bytes(t.shape, dtype_size(t.dtype), numel, nbytes)) {
      fail(tp + describe_tensor_type(t.dtype, t.shape) + at(shape->offset) +
           " has more than 2^64 bytes");
    }
    if (offsets->kind != JsonValue::Kind::kArray || offsets->items.size() != 2 ||
        offsets->items[0].kind != JsonValue::Kind::kInteger ||
        offsets->items[1].kind != JsonValue::Kind::kInteger) {
      fail(tp + "\"data_offsets\"" + at(offsets->offset) + " must be [begin, end], two integers");
    }
    t.begin = offsets->items[0].integer;
    t.end = offsets->items[1].integer;
    const std::string range = "data_offsets [" + std::to_string(t.begin) + ", " +
                              std::to_string(t.end) + ")" + at(offsets->offset);
    if (t.begin > t.end) fail(tp + range + " end before begin");
    if (t.end > buffer_size) {
      fail(tp + range + " out of range: the data buffer holds " + std::to_string(buffer_size) +
           " B (file bytes " + std::to_string(8 + n) + " to " + std::to_string(size) + ")");
    }
    if (t.end - t.begin != nbytes) {
      fail(tp + range + " hold " + std::to_string(t.end - t.begin) + " B but " +
           describe_tensor_type(t.dtype, t.shape) + " needs " + std::to_string(nbytes) + " B");
    }
    tensors_.push_back(std::move(t));
  }

  // The tensors, in offset order, must tile the buffer exactly.
  std::vector<const TensorInfo*> by_offset(tensors_.size());
  for (std::size_t i = 0; i < tensors_.size(); ++i) by_offset[i] = &tensors_[i];
  std::sort(by_offset.begin(), by_offset.end(), [](const TensorInfo* a, const TensorInfo* b) {
    if (a->begin != b->begin) return a->begin < b->begin;
    if (a->end != b->end) return a->end < b->end;
    return a->name < b->name;
  });
  std::uint64_t cursor = 0;
  const TensorInfo* prev = nullptr;
  for (const TensorInfo* t : by_offset) {
    const std::string range = "[" + std::to_string(t->begin) + ", " + std::to_string(t->end) + ")";
    if (t->begin < cursor) {
      fail("tensor " + quoted_for_message(t->name) + ": data_offsets " + range +
           " overlap tensor " + quoted_for_message(prev->name) + " [" +
           std::to_string(prev->begin) + ", " + std::to_string(prev->end) + ")");
    }
    if (t->begin > cursor) {
      fail("data buffer bytes [" + std::to_string(cursor) + ", " + std::to_string(t->begin) +
           ") belong to no tensor (a hole before tensor " + quoted_for_message(t->name) + " at " +
           range + ")");
    }
    cursor = t->end;
    prev = t;
  }
  if (cursor != buffer_size) {
    fail("data buffer bytes [" + std::to_string(cursor) + ", " + std::to_string(buffer_size) +
         ") at its end belong to no tensor (file bytes " + std::to_string(8 + n + cursor) + " to " +
         std::to_string(size) + ")");
  }

  std::sort(tensors_.begin(), tensors_.end(),
            [](const TensorInfo& a, const TensorInfo& b) { return a.name < b.name; });
}

// ---------------------------------------------------------------------------- queries

const TensorInfo* SafetensorsFile::find(std::string_view name) const {
  const auto it =
      std::lower_bound(tensors_.begin(), tensors_.end(), name,
                       [](const TensorInfo& t, std::string_view n) { return t.name < n; });
  return it != tensors_.end() && it->name == name ? &*it : nullptr;
}

const TensorInfo& SafetensorsFile::expect(std::string_view name, Dtype dtype,
                                          std::span<const std::int64_t> shape) const {
  const TensorInfo* t = find(name);
  const std::string wanted = describe_tensor_type(dtype, shape);
  if (!t) throw InitError(tensor_prefix(path_, name) + "missing (expected " + wanted + ")");
  if (t->dtype != dtype ||
      !std::equal(t->shape.begin(), t->shape.end(), shape.begin(), shape.end())) {
    throw InitError(tensor_prefix(path_, name) + "expected " + wanted + ", file has " +
                    describe_tensor_type(t->dtype, t->shape));
  }
  return *t;
}

const TensorInfo& SafetensorsFile::expect_float(std::string_view name,
                                                std::span<const std::int64_t> shape) const {
  const TensorInfo* t = find(name);
  const std::string wanted = "a float (F64/F32/F16/BF16) tensor of shape " +
                             describe_tensor_type(Dtype::kF32, shape).substr(4);
  if (!t) throw InitError(tensor_prefix(path_, name) + "missing (expected " + wanted + ")");
  if (!dtype_is_float(t->dtype) ||
      !std::equal(t->shape.begin(), t->shape.end(), shape.begin(), shape.end())) {
    throw InitError(tensor_prefix(path_, name) + "expected " + wanted + ", file has " +
                    describe_tensor_type(t->dtype, t->shape));
  }
  return *t;
}

void SafetensorsFile::check_exact_names(std::span<const std::string> names) const {
  std::vector<std::string_view> want(names.begin(), names.end());
  std::sort(want.begin(), want.end());
  want.erase(std::unique(want.begin(), want.end()), want.end());
  std::vector<std::string_view> missing;
  std::vector<std::string_view> unexpected;
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < want.size() || j < tensors_.size()) {
    if (j == tensors_.size() || (i < want.size() && want[i] < tensors_[j].name)) {
      missing.push_back(want[i++]);
    } else if (i == want.size() || tensors_[j].name < want[i]) {
      unexpected.push_back(tensors_[j++].name);
    } else {
      ++i;
      ++j;
    }
  }
  if (missing.empty() && unexpected.empty()) return;
  std::string msg = "tensor names differ from the expected " + std::to_string(want.size()) + ":";
  if (!missing.empty()) {
    msg += " " + std::to_string(missing.size()) + " missing " + join_names(missing);
  }
  if (!unexpected.empty()) {
    msg += (missing.empty() ? " " : "; ") + std::to_string(unexpected.size()) + " unexpected " +
           join_names(unexpected);
  }
  fail(msg);
}

void SafetensorsFile::check_exact_names(std::initializer_list<std::string_view> names) const {
  std::vector<std::string> v(names.begin(), names.end());
  check_exact_names(std::span<const std::string>(v));
}

void SafetensorsFile::to_f32(const TensorInfo& t, std::span<float> dst) const {
  std::uint64_t numel = 0;
  std::uint64_t nbytes = 0;
  if (!checked_bytes(t.shape, dtype_size(t.dtype), numel, nbytes) || t.begin > t.end ||
      t.end > buffer_.size() || t.end - t.begin != nbytes) {
    throw InitError(tensor_prefix(path_, t.name) + "is not a tensor of this file's data buffer");
  }
  if (!dtype_is_float(t.dtype)) {
    throw InitError(tensor_prefix(path_, t.name) + dtype_name(t.dtype) +
                    " cannot be converted to F32 (only F64, F32, F16, BF16)");
  }
  if (dst.size() != numel) {
    throw InitError(tensor_prefix(path_, t.name) + describe_tensor_type(t.dtype, t.shape) +
                    " has " + std::to_string(numel) + " elements, the destination holds " +
                    std::to_string(dst.size()));
  }
  const std::byte* src = buffer_.data() + t.begin;
  const auto count = static_cast<std::size_t>(numel);
  switch (t.dtype) {
    case Dtype::kF32:
      kernels::f32_copy(src, dst.data(), count);
      break;
    case Dtype::kF16:
      kernels::f16_to_f32(src, dst.data(), count);
      break;
    case Dtype::kBF16:
      kernels::bf16_to_f32(src, dst.data(), count);
      break;
    case Dtype::kF64:
      kernels::f64_to_f32(src, dst.data(), count);
      break;
    default:
      break;  // excluded above
  }
}

void SafetensorsFile::load_f32(std::string_view name, std::initializer_list<std::int64_t> shape,
                               std::span<float> dst) const {
  to_f32(expect_float(name, shape), dst);
}

// ---------------------------------------------------------------------------- writing

std::vector<std::byte> serialize_safetensors(
    const std::string& path, std::span<const TensorToWrite> tensors,
    const std::map<std::string, std::string, std::less<>>& metadata) {
  std::vector<const TensorToWrite*> sorted(tensors.size());
  for (std::size_t i = 0; i < tensors.size(); ++i) sorted[i] = &tensors[i];
  std::sort(sorted.begin(), sorted.end(),
            [](const TensorToWrite* a, const TensorToWrite* b) { return a->name < b->name; });

  std::string header = "{";
  if (!metadata.empty()) {
    header += "\"__metadata__\":{";
    bool first = true;
    for (const auto& [k, v] : metadata) {
      if (!is_valid_utf8(k) || !is_valid_utf8(v)) {
        throw InitError(prefix(path) + "metadata entry " + quoted_for_message(k) +
                        " is not valid UTF-8");
      }
      if (!first) header += ",";
      first = false;
      append_json_string(header, k);
      header += ":";
      append_json_string(header, v);
    }
    header += "}";
  }
  std::uint64_t offset = 0;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const TensorToWrite& t = *sorted[i];
    const std::string tp = tensor_prefix(path, t.name);
    if (const char* problem = name_problem(t.name)) throw InitError(tp + problem);
    if (i > 0 && sorted[i - 1]->name == t.name) throw InitError(tp + "given twice");
    std::uint64_t numel = 0;
    std::uint64_t nbytes = 0;
    if (!checked_bytes(t.shape, dtype_size(t.dtype), numel, nbytes)) {
      throw InitError(tp + describe_tensor_type(t.dtype, t.shape) +
                      " has a negative dimension or more than 2^64 bytes");
    }
    if (t.bytes.size() != nbytes) {
      throw InitError(tp + describe_tensor_type(t.dtype, t.shape) + " needs " +
                      std::to_string(nbytes) + " B, given " + std::to_string(t.bytes.size()));
    }
    if (header.size() > 1) header += ",";
    append_json_string(header, t.name);
    header += ":{\"dtype\":\"";
    header += dtype_name(t.dtype);
    header += "\",\"shape\":[";
    for (std::size_t d = 0; d < t.shape.size(); ++d) {
      if (d) header += ",";
      header += std::to_string(t.shape[d]);
    }
    header += "],\"data_offsets\":[" + std::to_string(offset) + "," +
              std::to_string(offset + nbytes) + "]}";
    offset += nbytes;
  }
  header += "}";
  while (header.size() % 8 != 0) header.push_back(' ');  // 8 + N is then a multiple of 8

  std::vector<std::byte> out(8 + header.size() + static_cast<std::size_t>(offset));
  const std::uint64_t n = header.size();
  std::memcpy(out.data(), &n, 8);
  std::memcpy(out.data() + 8, header.data(), header.size());
  std::byte* data = out.data() + 8 + header.size();
  for (const TensorToWrite* t : sorted) {
    if (!t->bytes.empty()) std::memcpy(data, t->bytes.data(), t->bytes.size());
    data += t->bytes.size();
  }
  return out;
}

void write_safetensors(const std::string& path, std::span<const TensorToWrite> tensors,
                       const std::map<std::string, std::string, std::less<>>& metadata) {
  const std::vector<std::byte> bytes = serialize_safetensors(path, tensors, metadata);
  const std::string tmp = path + ".tmp";
  {
    FilePtr f(std::fopen(tmp.c_str(), "wb"));
    if (!f) {
      throw InitError(prefix(path) + "cannot open '" + tmp +
                      "' for writing: " + std::strerror(errno));
    }
    if (std::fwrite(bytes.data(), 1, bytes.size(), f.get()) != bytes.size() ||
        std::fflush(f.get()) != 0) {
      const std::string err = std::strerror(errno);
      f.reset();
      std::remove(tmp.c_str());
      throw InitError(prefix(path) + "writing '" + tmp + "' failed: " + err);
    }
    if (std::fclose(f.release()) != 0) {
      const std::string err = std::strerror(errno);
      std::remove(tmp.c_str());
      throw InitError(prefix(path) + "closing '" + tmp + "' failed: " + err);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    std::remove(tmp.c_str());
    throw InitError(prefix(path) + "renaming '" + tmp + "' failed: " + err);
  }
}

}  // namespace gendp
