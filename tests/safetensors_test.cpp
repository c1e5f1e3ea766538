#include "core/safetensors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "core/init_error.h"
#include "kernels/half_float.h"
#include "tests/support/alloc_counter.h"

namespace gendp {
namespace {

using Bytes = std::vector<std::byte>;

template <class T>
Bytes bytes_of(const std::vector<T>& v) {
  Bytes b(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(b.data(), v.data(), b.size());
  return b;
}

// A raw file: length field (the header's size unless given), header text as given, data.
Bytes raw_file(const std::string& header, const Bytes& data = {},
               std::optional<std::uint64_t> length = std::nullopt) {
  const std::uint64_t n = length.value_or(header.size());
  Bytes b(8 + header.size() + data.size());
  std::memcpy(b.data(), &n, 8);
  std::memcpy(b.data() + 8, header.data(), header.size());
  if (!data.empty()) std::memcpy(b.data() + 8 + header.size(), data.data(), data.size());
  return b;
}

std::string header_of(const Bytes& file) {
  std::uint64_t n;
  std::memcpy(&n, file.data(), 8);
  return std::string(reinterpret_cast<const char*>(file.data() + 8), n);
}

// Asserts that fn throws InitError and the message holds every one of `parts`.
template <class Fn>
void expect_init_error(Fn&& fn, std::initializer_list<std::string> parts) {
  try {
    fn();
    ADD_FAILURE() << "expected InitError holding '" << *parts.begin() << "'";
  } catch (const InitError& e) {
    const std::string msg = e.what();
    for (const std::string& p : parts) {
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' not in: " << msg;
    }
  }
}

void expect_parse_error(const Bytes& file, std::initializer_list<std::string> parts) {
  expect_init_error([&] { SafetensorsFile::parse("bad.safetensors", file); }, parts);
  expect_init_error([&] { SafetensorsFile::parse("bad.safetensors", file); },
                    {"safetensors 'bad.safetensors': "});
}

// A fixed set of tensors of several dtypes, with their storage.
struct Sample {
  Sample() {
    f32 = {1.0f, -2.0f, 3.5f, 0.25f, -0.0f, 1e-3f};
    f16 = {0x3c00, 0xc100, 0x7bff, 0x0001};
    bf16 = {0x3f80, 0xc020, 0x7f80, 0xff80};
    f64 = {0.1, -1e300, 2.5};
    i64 = {-5, 1ll << 40};
    u8 = {1, 2, 3, 4, 5};
    scalar = {42.0f};
    tensors = {
        {"enc.weight", Dtype::kF32, {2, 3}, {}}, {"enc.half", Dtype::kF16, {4}, {}},
        {"dec.bf", Dtype::kBF16, {2, 2}, {}},    {"dec.f64", Dtype::kF64, {3}, {}},
        {"idx", Dtype::kI64, {2}, {}},           {"mask", Dtype::kU8, {5}, {}},
        {"scalar", Dtype::kF32, {}, {}},         {"empty", Dtype::kF32, {0, 4}, {}},
    };
    storage = {bytes_of(f32), bytes_of(f16), bytes_of(bf16),   bytes_of(f64),
               bytes_of(i64), bytes_of(u8),  bytes_of(scalar), Bytes{}};
    for (std::size_t i = 0; i < tensors.size(); ++i) tensors[i].bytes = storage[i];
    metadata = {{"format", "pt"}, {"note", "a \"quoted\"\tline\nwith \\ and \xc3\xa9"}};
  }
  std::vector<float> f32, scalar;
  std::vector<std::uint16_t> f16, bf16;
  std::vector<double> f64;
  std::vector<std::int64_t> i64;
  std::vector<std::uint8_t> u8;
  std::vector<TensorToWrite> tensors;
  std::vector<Bytes> storage;
  std::map<std::string, std::string, std::less<>> metadata;
};

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "gendp_safetensors_" + name;
}

TEST(Safetensors, RoundTripThroughAFile) {
  Sample s;
  const std::string path = temp_path("roundtrip.safetensors");
  write_safetensors(path, s.tensors, s.metadata);

  const SafetensorsPeek peek = SafetensorsFile::peek(path);
  EXPECT_EQ((8 + peek.header_bytes) % 8, 0u);
  std::vector<std::byte> storage(peek.file_bytes + 3);  // caller memory, sized by the peek
  const SafetensorsFile in_caller = SafetensorsFile::read(path, storage);
  SafetensorsFile file = SafetensorsFile::read(path);
  for (const SafetensorsFile* f : {static_cast<const SafetensorsFile*>(&file), &in_caller}) {
    EXPECT_EQ(f->path(), path);
    EXPECT_EQ(f->header_bytes(), peek.header_bytes);
    EXPECT_EQ(f->buffer().size(), peek.data_bytes);
    EXPECT_EQ(f->metadata(), s.metadata);
    ASSERT_EQ(f->tensors().size(), s.tensors.size());
    for (std::size_t i = 1; i < f->tensors().size(); ++i) {
      EXPECT_LT(f->tensors()[i - 1].name, f->tensors()[i].name);  // sorted by name
    }
    for (const TensorToWrite& t : s.tensors) {
      const TensorInfo* info = f->find(t.name);
      ASSERT_NE(info, nullptr) << t.name;
      EXPECT_EQ(info->dtype, t.dtype);
      EXPECT_EQ(info->shape, t.shape);
      const auto d = f->data(*info);
      ASSERT_EQ(d.size(), t.bytes.size());
      EXPECT_TRUE(d.empty() || std::memcmp(d.data(), t.bytes.data(), d.size()) == 0) << t.name;
    }
  }
  // Moving keeps the owned bytes where they are.
  SafetensorsFile moved = std::move(file);
  std::vector<float> w(6);
  moved.load_f32("enc.weight", {2, 3}, w);
  EXPECT_EQ(w, s.f32);
  EXPECT_EQ(moved.find("nope"), nullptr);
  std::remove(path.c_str());
}

TEST(Safetensors, WriterLayoutIsSpecConformant) {
  const std::vector<float> a = {1, 2};
  const std::vector<std::uint16_t> b = {0x3c00};
  const Bytes ab = bytes_of(a), bb = bytes_of(b);
  const std::vector<TensorToWrite> t = {{"z", Dtype::kF32, {2}, ab}, {"a", Dtype::kF16, {1}, bb}};
  const Bytes file = serialize_safetensors("mem", t, {{"format", "pt"}});
  const std::string h = header_of(file);
  const std::string want =
      "{\"__metadata__\":{\"format\":\"pt\"},"
      "\"a\":{\"dtype\":\"F16\",\"shape\":[1],\"data_offsets\":[0,2]},"
      "\"z\":{\"dtype\":\"F32\",\"shape\":[2],\"data_offsets\":[2,10]}}";
  ASSERT_EQ(h.substr(0, want.size()), want);
  EXPECT_EQ(h.find_first_not_of(' ', want.size()), std::string::npos);  // padding is spaces
  EXPECT_EQ((8 + h.size()) % 8, 0u);
  ASSERT_EQ(file.size(), 8 + h.size() + 10);
  EXPECT_EQ(std::memcmp(file.data() + 8 + h.size(), bb.data(), 2), 0);  // data in name order
  EXPECT_EQ(std::memcmp(file.data() + 8 + h.size() + 2, ab.data(), 8), 0);
  // Empty: "{}" padded.
  const Bytes empty = serialize_safetensors("mem", {});
  EXPECT_EQ(header_of(empty), "{}      ");
  EXPECT_TRUE(SafetensorsFile::parse("mem", empty).tensors().empty());
}

TEST(Safetensors, ReadsHandWrittenHeaderInAnyOrderWithEscapes) {
  // Entries out of offset order, fields in any order, whitespace, escapes, no metadata.
  const std::string h =
      "{ \"b\\u00e9\\ud83d\\ude00\" : {\"shape\": [2], \"data_offsets\": [8, 16], \"dtype\": "
      "\"F32\"},\n\t\"a\\/x\":{\"dtype\":\"BF16\",\"shape\":[1,2],\"data_offsets\":[4,8]},"
      "\"s\":{\"dtype\":\"BOOL\",\"shape\":[4],\"data_offsets\":[0,4]} }   ";
  Bytes data(16);
  const SafetensorsFile f = SafetensorsFile::parse("hand", raw_file(h, data));
  ASSERT_EQ(f.tensors().size(), 3u);
  EXPECT_NE(f.find("a/x"), nullptr);
  EXPECT_NE(f.find("b\xc3\xa9\xf0\x9f\x98\x80"), nullptr);
  EXPECT_EQ(f.find("s")->dtype, Dtype::kBool);
  EXPECT_TRUE(f.metadata().empty());
}

TEST(Safetensors, ConvertsFloatDtypesToF32) {
  Sample s;
  const Bytes file = serialize_safetensors("mem", s.tensors, s.metadata);
  const SafetensorsFile f = SafetensorsFile::parse("mem", file);
  std::vector<float> out(4);
  f.load_f32("enc.half", {4}, out);
  EXPECT_EQ(out[0], 1.0f);
  EXPECT_EQ(out[1], -2.5f);
  EXPECT_EQ(out[2], 65504.0f);
  EXPECT_EQ(out[3], std::ldexp(1.0f, -24));
  f.load_f32("dec.bf", {2, 2}, out);
  EXPECT_EQ(out[0], 1.0f);
  EXPECT_EQ(out[1], -2.5f);
  EXPECT_TRUE(std::isinf(out[2]) && out[2] > 0);
  EXPECT_TRUE(std::isinf(out[3]) && out[3] < 0);
  std::vector<float> three(3);
  f.load_f32("dec.f64", {3}, three);
  EXPECT_EQ(three[0], 0.1f);
  EXPECT_TRUE(std::isinf(three[1]) && three[1] < 0);
  EXPECT_EQ(three[2], 2.5f);
  std::vector<float> one(1);
  f.load_f32("scalar", {}, one);
  EXPECT_EQ(one[0], 42.0f);
  std::vector<float> none;
  f.load_f32("empty", {0, 4}, none);
}

TEST(Safetensors, ConversionIntoPreallocatedSpanAllocatesNothing) {
  std::vector<std::uint16_t> big(4096);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<std::uint16_t>(i * 13);
  const Bytes bb = bytes_of(big);
  const std::vector<TensorToWrite> t = {{"w", Dtype::kF16, {64, 64}, bb},
                                        {"v", Dtype::kBF16, {4096}, bb}};
  const Bytes file = serialize_safetensors("mem", t);
  const SafetensorsFile f = SafetensorsFile::parse("mem", file);
  const TensorInfo& w = f.expect("w", Dtype::kF16, {64, 64});
  const TensorInfo& v = f.expect("v", Dtype::kBF16, {4096});
  std::vector<float> dst(4096);
  test::AllocCounter counter;
  for (int rep = 0; rep < 20; ++rep) {
    f.to_f32(w, dst);
    f.to_f32(v, dst);
    (void)f.data(w);
    (void)f.find("w");
  }
  EXPECT_EQ(counter.allocations(), 0u);
  EXPECT_EQ(dst[1], kernels::bf16_to_f32_scalar(13));
}

TEST(Safetensors, ExpectNamesFileTensorExpectedAndActual) {
  Sample s;
  const Bytes file = serialize_safetensors("w.safetensors", s.tensors);
  const SafetensorsFile f = SafetensorsFile::parse("w.safetensors", file);
  EXPECT_EQ(&f.expect("enc.weight", Dtype::kF32, {2, 3}), f.find("enc.weight"));
  expect_init_error([&] { f.expect("enc.bias", Dtype::kF32, {3}); },
                    {"safetensors 'w.safetensors'", "\"enc.bias\"", "missing", "F32 [3]"});
  expect_init_error(
      [&] {
        f.expect("enc.weight", Dtype::kF32, {3, 2});
      },
      {"'w.safetensors'", "\"enc.weight\"", "expected F32 [3, 2]", "file has F32 [2, 3]"});
  expect_init_error(
      [&] {
        f.expect("enc.weight", Dtype::kF16, {2, 3});
      },
      {"'w.safetensors'", "\"enc.weight\"", "expected F16 [2, 3]", "file has F32 [2, 3]"});
  expect_init_error([&] { f.expect("scalar", Dtype::kF32, {1}); },
                    {"\"scalar\"", "expected F32 [1]", "file has F32 []"});
  expect_init_error([&] { f.expect_float("idx", {2}); }, {"\"idx\"", "file has I64 [2]"});
  std::vector<float> wrong(5);
  expect_init_error([&] { f.to_f32(*f.find("enc.weight"), wrong); },
                    {"'w.safetensors'", "\"enc.weight\"", "6 elements", "holds 5"});
  std::vector<float> two(2);
  expect_init_error([&] { f.to_f32(*f.find("idx"), two); }, {"\"idx\"", "I64 cannot be converted"});
  TensorInfo foreign = *f.find("enc.weight");
  foreign.end += 1000;
  expect_init_error([&] { f.to_f32(foreign, wrong); }, {"\"enc.weight\"", "not a tensor"});
}

TEST(Safetensors, CheckExactNamesListsMissingAndUnexpected) {
  Sample s;
  const Bytes file = serialize_safetensors("w.safetensors", s.tensors);
  const SafetensorsFile f = SafetensorsFile::parse("w.safetensors", file);
  f.check_exact_names(
      {"enc.weight", "enc.half", "dec.bf", "dec.f64", "idx", "mask", "scalar", "empty", "idx"});
  expect_init_error(
      [&] {
        f.check_exact_names({"enc.weight", "enc.half", "dec.bf", "dec.f64", "idx", "scalar",
                             "empty", "enc.bias", "head.w"});
      },
      {"'w.safetensors'", "2 missing [\"enc.bias\", \"head.w\"]", "1 unexpected [\"mask\"]"});
  const std::vector<std::string> only = {"idx"};
  expect_init_error([&] { f.check_exact_names(only); }, {"7 unexpected", "\"dec.bf\""});
}

TEST(Safetensors, RejectsBadLengthField) {
  expect_parse_error(Bytes(5), {"file is 5 B", "8-byte header length"});
  expect_parse_error(Bytes{}, {"file is 0 B"});
  expect_parse_error(raw_file("{}", {}, 3), {"header length 3", "file byte 0", "exceeds the 2 B"});
  expect_parse_error(raw_file("{}", {}, UINT64_MAX), {"header length 18446744073709551615"});
  expect_parse_error(raw_file("{}", {}, UINT64_MAX - 7), {"header length 18446744073709551608"});
  expect_parse_error(raw_file("{}", {}, 100'000'001), {"header length 100000001", "limit"});
  expect_parse_error(raw_file("{}", {}, 1), {"header length 1", "below the 2 bytes"});
  expect_parse_error(raw_file("{}", {}, 0), {"header length 0"});
  expect_parse_error(raw_file(" {}"), {"header byte 0 (file byte 8)", "must start with '{'"});
  expect_parse_error(raw_file("[]"), {"must start with '{'"});
  // peek() applies the same checks to a file on disk.
  const std::string path = temp_path("badlen.safetensors");
  const Bytes b = raw_file("{}", {}, 99);
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  ASSERT_NE(fp, nullptr);
  std::fwrite(b.data(), 1, b.size(), fp);
  std::fclose(fp);
  expect_init_error([&] { SafetensorsFile::peek(path); }, {path, "header length 99"});
  expect_init_error([&] { SafetensorsFile::read(path); }, {path, "header length 99"});
  std::vector<std::byte> small(4);
  expect_init_error([&] { SafetensorsFile::read(path, small); }, {path, "storage holds 4 B"});
  std::remove(path.c_str());
  expect_init_error([&] { SafetensorsFile::read(path); }, {path, "cannot open"});
  expect_init_error([&] { SafetensorsFile::read(::testing::TempDir()); },
                    {"is not a regular file"});
}

TEST(Safetensors, RejectsMalformedJson) {
  const auto ones = [](int n) {
    std::string a = "[";
    for (int i = 0; i < n; ++i) a += i ? ",1" : "1";
    return a + "]";
  };
  struct Case {
    std::string header;
    std::string part;
  };
  const std::vector<Case> cases = {
      {"{}x", "header byte 2 (file byte 10): unexpected 'x' after the top-level value"},
      {"{\"a\"", "expected ':' after a key, found end of header"},
      {"{\"a", "header byte 1 (file byte 9): unterminated string"},
      {"{\"a\":{}", "',' or '}' in an object"},
      {"{\"a\":{},}", "expected a string key, found '}'"},
      {"{\"__metadata__\":{\"k\":[1,]}}", "expected a value, found ']'"},
      {"{\"a\\q\":{}}", "unknown escape \\'q'"},
      {"{\"a\\u12g4\":{}}", "bad hex digit 'g'"},
      {"{\"a\\u12", "truncated \\u escape"},
      {"{\"\\udc00\":{}}", "lone low surrogate"},
      {"{\"\\ud800x\":{}}", "high surrogate not followed"},
      {"{\"\\ud800\\u0041\":{}}", "non-low surrogate"},
      {"{\"a\xff\":{}}", "header byte 3 (file byte 11): invalid UTF-8 (byte 0xff)"},
      {"{\"a\xc0\x80\":{}}", "invalid UTF-8"},
      {"{\"a\xed\xa0\x80\":{}}", "invalid UTF-8"},
      {"{\"a\xe2\x82\":{}}", "invalid UTF-8"},
      {"{\"a\tb\":{}}", "raw control character byte 0x09"},
      {"{\"__metadata__\":{\"k\":-1}}", "negative numbers are not supported"},
      {"{\"__metadata__\":{\"k\":1.5}}", "fractions and exponents"},
      {"{\"__metadata__\":{\"k\":1e3}}", "fractions and exponents"},
      {"{\"__metadata__\":{\"k\":true}}", "true/false/null"},
      {"{\"__metadata__\":null}", "true/false/null"},
      {"{\"__metadata__\":{\"k\":01}}", "leading zero"},
      {"{\"__metadata__\":{\"k\":18446744073709551616}}", "does not fit in 64 bits"},
      {"{\"a\":" + std::string(40, '[') + std::string(40, ']') + "}", "nesting deeper than 16"},
      {"{\"a\":{\"shape\":" + ones(65) + "}}", "array longer than 64 elements"},
      {"{\"a\":{},\"a\":{}}",
       "header byte 8 (file byte 16): duplicate key \"a\" (first at header byte 1)"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.header);
    expect_parse_error(raw_file(c.header), {c.part});
  }
}

std::string entry(const std::string& name, const std::string& dtype, const std::string& shape,
                  const std::string& offsets) {
  return "\"" + name + "\":{\"dtype\":" + dtype + ",\"shape\":" + shape +
         ",\"data_offsets\":" + offsets + "}";
}

TEST(Safetensors, RejectsBadTensorEntries) {
  const Bytes d16(16);
  struct Case {
    std::string header;
    std::vector<std::string> parts;
  };
  const std::vector<Case> cases = {
      {"{" + entry("", "\"F32\"", "[1]", "[0,4]") + "}", {"tensor \"\"", "name is empty"}},
      {"{" + entry("a\\u0001b", "\"F32\"", "[1]", "[0,4]") + "}",
       {"tensor \"a\\x01b\"", "control character"}},
      {"{" + entry("a\\u007f", "\"F32\"", "[1]", "[0,4]") + "}", {"control character"}},
      {"{" + entry("a\\u0085", "\"F32\"", "[1]", "[0,4]") + "}", {"control character"}},
      {"{\"w\":[1]}", {"tensor \"w\"", "entry (header byte 5) must be an object, found array"}},
      {"{\"w\":{\"dtype\":\"F32\",\"shape\":[1],\"data_offsets\":[0,4],\"extra\":1}}",
       {"tensor \"w\"", "unknown field \"extra\""}},
      {"{\"w\":{\"dtype\":\"F32\",\"data_offsets\":[0,4]}}",
       {"tensor \"w\"", "missing field \"shape\""}},
      {"{\"w\":{\"shape\":[1],\"data_offsets\":[0,4]}}",
       {"tensor \"w\"", "missing field \"dtype\""}},
      {"{\"w\":{\"dtype\":\"F32\",\"shape\":[1]}}", {"missing field \"data_offsets\""}},
      {"{" + entry("w", "4", "[1]", "[0,4]") + "}", {"\"w\"", "\"dtype\"", "must be a string"}},
      {"{" + entry("w", "\"F31\"", "[1]", "[0,4]") + "}",
       {"\"w\"", "unknown dtype \"F31\"", "BF16"}},
      {"{" + entry("w", "\"F32\"", "4", "[0,4]") + "}", {"\"w\"", "\"shape\"", "must be an array"}},
      {"{" + entry("w", "\"F32\"", "[\"4\"]", "[0,4]") + "}",
       {"\"w\"", "\"shape\" element", "must be an integer, found string"}},
      {"{" + entry("w", "\"F32\"", "[9223372036854775808]", "[0,4]") + "}",
       {"\"w\"", "exceeds INT64_MAX"}},
      {"{" + entry("w", "\"F32\"", "[4294967296,4294967296]", "[0,4]") + "}",
       {"\"w\"", "F32 [4294967296, 4294967296]", "more than 2^64 bytes"}},
      {"{" + entry("w", "\"F32\"", "[4611686018427387904]", "[0,4]") + "}",
       {"\"w\"", "more than 2^64 bytes"}},  // numel fits, bytes do not
      {"{" + entry("w", "\"F32\"", "[1]", "[0]") + "}", {"\"w\"", "must be [begin, end]"}},
      {"{" + entry("w", "\"F32\"", "[1]", "[0,4,8]") + "}", {"\"w\"", "must be [begin, end]"}},
      {"{" + entry("w", "\"F32\"", "[1]", "{}") + "}", {"\"w\"", "must be [begin, end]"}},
      {"{" + entry("w", "\"F32\"", "[0]", "[8,4]") + "}", {"\"w\"", "[8, 4)", "end before begin"}},
      {"{" + entry("w", "\"F32\"", "[8]", "[0,32]") + "}",
       {"\"w\"", "data_offsets [0, 32)", "out of range", "holds 16 B"}},
      {"{" + entry("w", "\"F32\"", "[1]", "[0,18446744073709551615]") + "}", {"out of range"}},
      {"{" + entry("w", "\"F32\"", "[3]", "[0,16]") + "}",
       {"\"w\"", "hold 16 B but F32 [3] needs 12 B"}},
      {"{" + entry("a", "\"F32\"", "[2]", "[0,8]") + "," + entry("b", "\"F32\"", "[3]", "[4,16]") +
           "}",
       {"tensor \"b\": data_offsets [4, 16) overlap tensor \"a\" [0, 8)"}},
      {"{" + entry("a", "\"F32\"", "[2]", "[0,8]") + "," + entry("b", "\"F32\"", "[0]", "[4,4]") +
           "," + entry("c", "\"F32\"", "[2]", "[8,16]") + "}",
       {"tensor \"b\"", "overlap tensor \"a\""}},
      {"{" + entry("a", "\"F32\"", "[2]", "[0,8]") + "," + entry("b", "\"F32\"", "[1]", "[12,16]") +
           "}",
       {"bytes [8, 12) belong to no tensor", "hole before tensor \"b\""}},
      {"{" + entry("a", "\"F32\"", "[2]", "[8,16]") + "}", {"bytes [0, 8)", "hole"}},
      {"{" + entry("a", "\"F32\"", "[2]", "[0,8]") + "}",
       {"bytes [8, 16) at its end belong to no tensor"}},
      {"{}", {"bytes [0, 16) at its end"}},
      {"{\"__metadata__\":[]}", {"\"__metadata__\"", "must be an object, found array"}},
      {"{\"__metadata__\":{\"k\":{}}}", {"\"__metadata__\" value of \"k\"", "must be a string"}},
      {"{\"__metadata__\":{},\"__metadata__\":{}}", {"duplicate key \"__metadata__\""}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.header);
    const Bytes file = raw_file(c.header, d16);
    for (const std::string& p : c.parts) expect_parse_error(file, {p});
  }
  // And accepted: zero-size tensors at the edges, out-of-order entries, a scalar.
  const std::string ok = "{" + entry("z0", "\"F32\"", "[0]", "[0,0]") + "," +
                         entry("b", "\"F32\"", "[]", "[12,16]") + "," +
                         entry("a", "\"I8\"", "[3,4]", "[0,12]") + "," +
                         entry("z1", "\"F16\"", "[2,0]", "[16,16]") + "}";
  const SafetensorsFile f = SafetensorsFile::parse("ok", raw_file(ok, d16));
  EXPECT_EQ(f.tensors().size(), 4u);
  EXPECT_EQ(f.find("b")->numel(), 1u);
}

TEST(Safetensors, WriterRejectsBadInput) {
  const Bytes b8(8);
  auto one = [&](TensorToWrite t) {
    std::vector<TensorToWrite> v = {std::move(t)};
    serialize_safetensors("out.safetensors", v);
  };
  expect_init_error(
      [&] {
        one({"w", Dtype::kF32, {3}, b8});
      },
      {"'out.safetensors'", "\"w\"", "F32 [3] needs 12 B, given 8"});
  expect_init_error([&] { one({"w", Dtype::kF32, {-2}, b8}); }, {"\"w\"", "negative dimension"});
  expect_init_error([&] { one({"", Dtype::kF32, {2}, b8}); }, {"name is empty"});
  expect_init_error([&] { one({"__metadata__", Dtype::kF32, {2}, b8}); }, {"reserved"});
  expect_init_error([&] { one({"a\nb", Dtype::kF32, {2}, b8}); }, {"control character"});
  expect_init_error([&] { one({"a\xff", Dtype::kF32, {2}, b8}); }, {"not valid UTF-8"});
  const std::vector<TensorToWrite> dup = {{"w", Dtype::kF32, {2}, b8}, {"w", Dtype::kU8, {8}, b8}};
  expect_init_error([&] { serialize_safetensors("out.safetensors", dup); },
                    {"'out.safetensors'", "\"w\"", "given twice"});
  expect_init_error([&] { serialize_safetensors("o", {}, {{"k", "\xff"}}); }, {"\"k\"", "UTF-8"});
  expect_init_error([&] { write_safetensors("/nonexistent-dir/x.safetensors", {}); },
                    {"/nonexistent-dir/x.safetensors", "cannot open"});
}

// ------------------------------------------------------------------ corruption / fuzz

struct FuzzStats {
  int accepted = 0;
  int rejected = 0;
};

// Parses a corrupted image held in exactly-sized memory (so ASan sees any read past it):
// either InitError naming the file, or a file whose every tensor lies inside its buffer
// and converts.
void check_corrupt(const Bytes& image, FuzzStats& stats) {
  const Bytes exact(image);
  try {
    const SafetensorsFile f = SafetensorsFile::parse("fuzz", exact);
    ++stats.accepted;
    std::uint64_t total = 0;
    for (const TensorInfo& t : f.tensors()) {
      ASSERT_LE(t.begin, t.end);
      ASSERT_LE(t.end, f.buffer().size());
      ASSERT_EQ(t.bytes(), t.numel() * dtype_size(t.dtype));
      total += t.bytes();
      const auto d = f.data(t);
      ASSERT_EQ(d.size(), t.bytes());
      if (dtype_is_float(t.dtype)) {
        std::vector<float> out(static_cast<std::size_t>(t.numel()));
        f.to_f32(t, out);
      }
    }
    ASSERT_EQ(total, f.buffer().size());  // exact cover
    ASSERT_EQ(8 + f.header_bytes() + f.buffer().size(), exact.size());
  } catch (const InitError& e) {
    ++stats.rejected;
    ASSERT_EQ(std::string(e.what()).rfind("safetensors 'fuzz': ", 0), 0u) << e.what();
  }
}

TEST(Safetensors, CorruptionFuzzNeverCrashes) {
  Sample s;
  const Bytes base = serialize_safetensors("fuzz", s.tensors, s.metadata);
  const std::string header = header_of(base);
  const std::size_t header_end = 8 + header.size();
  const Bytes data(base.begin() + static_cast<std::ptrdiff_t>(header_end), base.end());
  std::mt19937_64 rng(20240611);
  FuzzStats stats;
  int iterations = 0;
  auto run = [&](const Bytes& image) {
    ++iterations;
    check_corrupt(image, stats);
  };

  // 1. Truncation at every length of the file.
  for (std::size_t len = 0; len <= base.size(); ++len) run(Bytes(base.begin(), base.begin() + len));

  // 2. Bit flips (mostly in the length field and header).
  for (int i = 0; i < 4000; ++i) {
    Bytes b = base;
    const int flips = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < flips; ++k) {
      const std::size_t pos = rng() % 10 ? rng() % header_end : rng() % b.size();
      b[pos] ^= static_cast<std::byte>(1u << (rng() % 8));
    }
    run(b);
  }

  // 3. Random header bytes (JSON punctuation, digits, quotes, anything).
  const std::string punct = "{}[]:,\"\\u0123456789 -.eEtn\t\n\x01\x7f\xc3\xa9\xff";
  for (int i = 0; i < 3000; ++i) {
    Bytes b = base;
    const int n = 1 + static_cast<int>(rng() % 6);
    for (int k = 0; k < n; ++k) {
      const std::size_t pos = 8 + rng() % header.size();
      b[pos] = static_cast<std::byte>(rng() % 2 ? punct[rng() % punct.size()] : rng() & 0xff);
    }
    run(b);
  }

  // 4. JSON token splices: delete a span, insert a token; keep or fix the length field.
  const std::vector<std::string> tokens = {"{",
                                           "}",
                                           "[",
                                           "]",
                                           ",",
                                           ":",
                                           "\"",
                                           "\"\"",
                                           "0",
                                           "1",
                                           "8",
                                           "16",
                                           "-1",
                                           "1.5",
                                           "1e9",
                                           "18446744073709551615",
                                           "18446744073709551616",
                                           "9223372036854775808",
                                           "true",
                                           "null",
                                           "\"__metadata__\"",
                                           "\"dtype\"",
                                           "\"shape\"",
                                           "\"data_offsets\"",
                                           "\"F32\"",
                                           "\"F16\"",
                                           "\"BF16\"",
                                           "\"BOOL\"",
                                           "\"X\"",
                                           "[0,0]",
                                           "[]",
                                           "[4294967296,4294967296]",
                                           "\\u0000",
                                           "\\ud800",
                                           "\\udc00",
                                           "\\\"",
                                           "\\",
                                           "{\"a\":{}}",
                                           "\"enc.weight\"",
                                           "  ",
                                           "\x80"};
  for (int i = 0; i < 6000; ++i) {
    std::string h = header;
    const int splices = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < splices; ++k) {
      const std::size_t pos = rng() % (h.size() + 1);
      const std::size_t del = std::min<std::size_t>(rng() % 6, h.size() - pos);
      h.replace(pos, del, tokens[rng() % tokens.size()]);
    }
    const std::uint64_t n = rng() % 4 ? h.size() : header.size();
    Bytes b = raw_file(h, data, n);
    if (n > h.size()) b.resize(std::min<std::size_t>(b.size(), 8 + h.size() + data.size()));
    run(b);
  }

  // 5. Offsets rewritten to random small values (overlaps, holes, out of range).
  for (int i = 0; i < 3000; ++i) {
    std::string h = header;
    for (std::size_t p = h.find("data_offsets\":["); p != std::string::npos;
         p = h.find("data_offsets\":[", p + 1)) {
      if (rng() % 3) continue;
      const std::size_t open = p + 15;
      const std::size_t close = h.find(']', open);
      const std::uint64_t a = rng() % (data.size() + 4);
      const std::uint64_t c = rng() % 2 ? a + 4 * (rng() % 8) : rng() % (data.size() + 4);
      h.replace(open, close - open, std::to_string(a) + "," + std::to_string(c));
    }
    run(raw_file(h, data));
  }

  // 6. Length-field mutations around the true value and random.
  for (int i = 0; i < 1000; ++i) {
    Bytes b = base;
    std::uint64_t n = header.size();
    n = rng() % 2 ? n + (rng() % 33) - 16 : rng();
    std::memcpy(b.data(), &n, 8);
    run(b);
  }

  RecordProperty("iterations", iterations);
  RecordProperty("accepted", stats.accepted);
  RecordProperty("rejected", stats.rejected);
  std::printf("[ fuzz     ] %d corrupted images: %d accepted (in bounds), %d InitError\n",
              iterations, stats.accepted, stats.rejected);
  EXPECT_GT(iterations, 17000);
  EXPECT_GT(stats.accepted, 0);  // e.g. flips inside the data or the padding
  EXPECT_GT(stats.rejected, 0);
}

}  // namespace
}  // namespace gendp
