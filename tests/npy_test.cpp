// .npy reader/writer (strict, named errors, corruption fuzz), reference descriptors loaded
// from and computed into the authors' (S, D) float32 layout, and the colour test backbone.
#include "core/npy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "core/color_backbone.h"
#include "core/init_error.h"
#include "core/reference_descriptors.h"
#include "tests/support/alloc_counter.h"

namespace gendp {
namespace {

std::vector<std::byte> bytes_of(const std::string& s) {
  std::vector<std::byte> b(s.size());
  std::memcpy(b.data(), s.data(), s.size());
  return b;
}

// A file as np.save writes it (NumPy format 1.0: magic, version, uint16 LE header length,
// the dict padded with spaces to a 64-byte boundary and a newline, then the data).
std::string numpy_file(const std::string& dict, const std::string& data, int major = 1) {
  const std::size_t prefix = major == 1 ? 10 : 12;
  std::string h = dict;
  while ((prefix + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  std::string f = "\x93NUMPY";
  f += static_cast<char>(major);
  f += '\0';
  for (std::size_t k = 0; k < (major == 1 ? 2u : 4u); ++k)
    f += static_cast<char>((h.size() >> (8 * k)) & 0xff);
  return f + h + data;
}

std::string floats(std::initializer_list<float> v) {
  std::string s(v.size() * 4, '\0');
  std::memcpy(s.data(), std::data(v), s.size());
  return s;
}

std::string error_of(const std::string& file) {
  try {
    parse_npy_f32(bytes_of(file), "x.npy");
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

TEST(Npy, WritesWhatNumpyWrites) {
  const std::vector<float> v = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  const std::int64_t shape[2] = {3, 4};
  const std::vector<std::byte> ours = encode_npy_f32(shape, v);
  const std::string want = numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }",
                                      std::string(reinterpret_cast<const char*>(v.data()), 48));
  ASSERT_EQ(ours.size(), want.size());
  EXPECT_EQ(std::memcmp(ours.data(), want.data(), want.size()), 0);
  EXPECT_EQ(ours.size(), 128u + 48u);  // data 64-byte aligned
  const std::int64_t one[1] = {5};
  const std::vector<std::byte> v1 = encode_npy_f32(one, std::vector<float>(5, 1.5f));
  ASSERT_EQ(v1.size(), 128u + 20u);
  const std::string h(reinterpret_cast<const char*>(v1.data()) + 10, 118);
  EXPECT_NE(h.find("'shape': (5,), }"), std::string::npos) << h;
}

TEST(Npy, RoundTripsShapesAndBits) {
  std::mt19937 rng(1);
  const std::vector<std::vector<std::int64_t>> shapes = {{3, 1024}, {0}, {},
                                                         {2, 3, 4}, {1}, {7, 0, 2}};
  for (const auto& shape : shapes) {
    std::size_t n = 1;
    for (auto d : shape) n *= d;
    std::vector<float> v(n);
    for (auto& x : v) x = std::uniform_real_distribution<float>(-5, 5)(rng);
    if (n > 2) {
      v[1] = std::numeric_limits<float>::quiet_NaN();
      v[2] = -0.0f;
    }
    const NpyArray a = parse_npy_f32(encode_npy_f32(shape, v), "rt.npy");
    EXPECT_EQ(a.shape, shape);
    ASSERT_EQ(a.data.size(), n);
    if (n > 0) {
      EXPECT_EQ(std::memcmp(a.data.data(), v.data(), n * 4), 0);
    }
  }
  // NumPy's 32-dimension limit holds for writing too.
  const std::vector<std::int64_t> many(33, 1);
  EXPECT_THROW(encode_npy_f32(many, std::vector<float>{3.0f}), InitError);
}

TEST(Npy, AcceptsHeaderVariantsNumpyProduces) {
  const std::string d = floats({1, 2});
  for (const std::string& dict :
       {std::string("{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }"),
        std::string("{'shape': (2,), 'fortran_order': False, 'descr': '<f4'}"),
        std::string("{\"descr\": \"<f4\", \"fortran_order\": False, \"shape\": (2L,)}"),
        std::string("{'descr':'<f4','fortran_order':False,'shape':(1, 2)}")}) {
    for (int major : {1, 2, 3}) {
      const NpyArray a = parse_npy_f32(bytes_of(numpy_file(dict, d, major)), "v.npy");
      EXPECT_EQ(a.data, (std::vector<float>{1, 2})) << dict;
    }
  }
}

TEST(Npy, RejectsWithNamedErrors) {
  const std::string ok = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }";
  const std::string d4 = floats({1, 2, 3, 4});
  EXPECT_EQ(error_of(numpy_file(ok, d4)), "");
  struct Case {
    std::string file;
    const char* needle;
  };
  std::string bad_version = numpy_file(ok, d4);
  bad_version[6] = 4;
  std::string long_len = numpy_file(ok, d4);
  long_len[8] = '\xff';
  long_len[9] = '\x7f';
  std::string no_newline = numpy_file(ok, d4);
  no_newline[127] = ' ';
  std::string non_ascii = numpy_file(ok, d4);
  non_ascii[100] = '\xe9';
  const Case cases[] = {
      {"PK\x03\x04 not npy", "missing the \\x93NUMPY magic"},
      {bad_version, "unsupported .npy version 4.0"},
      {std::string("\x93NUMPY\x01\x00\x10", 9), "truncated in the header length"},
      {long_len, "exceeds the file"},
      {no_newline, "does not end with a newline"},
      {non_ascii, "not ASCII"},
      {numpy_file("{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }", d4 + d4),
       "dtype '<f8', expected '<f4'"},
      {numpy_file("{'descr': '>f4', 'fortran_order': False, 'shape': (2, 2), }", d4),
       "dtype '>f4'"},
      {numpy_file("{'descr': '<i4', 'fortran_order': False, 'shape': (2, 2), }", d4),
       "dtype '<i4'"},
      {numpy_file("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", d4),
       "Fortran order"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }", d4),
       "truncated: shape (2, 3) needs 24 data bytes, the file has 16"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }", d4),
       "4 trailing bytes"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (-2, 2), }", d4),
       "non-negative integers"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': [2, 2], }", d4),
       "to open 'shape'"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False}", d4), "lacks 'shape'"},
      {numpy_file("{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (2, 2)}", d4),
       "repeats 'descr'"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), 'x': 1}", d4),
       "unexpected key 'x'"},
      {numpy_file("{'descr': '<f4', 'fortran_order': Nope, 'shape': (2, 2)}", d4), "True or False"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (4294967296, 4294967296), }",
                  d4),
       "too large"},
      {numpy_file("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), } extra", d4),
       "text after the dict"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.file);
    EXPECT_EQ(e.rfind("npy 'x.npy': ", 0), 0u) << e;
    EXPECT_NE(e.find(c.needle), std::string::npos) << e << " / wanted: " << c.needle;
  }
  try {
    read_npy_f32("/nonexistent/dir/sel_feats.npy");
    ADD_FAILURE();
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/dir/sel_feats.npy': cannot open"),
              std::string::npos);
  }
}

// Mutated, truncated and extended files: the parser either accepts a consistent array or
// throws an InitError naming the file; never anything else (run under ASan/UBSan too).
TEST(Npy, CorruptionFuzz) {
  std::mt19937 rng(2024);
  const std::int64_t shape[2] = {3, 5};
  std::vector<float> v(15, 0.25f);
  const std::vector<std::byte> good = encode_npy_f32(shape, v);
  int accepted = 0, rejected = 0;
  for (int iter = 0; iter < 20000; ++iter) {
    std::vector<std::byte> f = good;
    const int kind = iter % 4;
    if (kind == 0 || kind == 3) {
      const int flips = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < flips; ++k) {
        // Mostly inside the header, where the structure is.
        const std::size_t at = rng() % 3 ? rng() % 128 : rng() % f.size();
        f[at] = static_cast<std::byte>(rng() & 0xff);
      }
    }
    if (kind == 1) f.resize(rng() % f.size());
    if (kind == 2) {
      const std::size_t at = rng() % f.size();
      f.insert(f.begin() + static_cast<std::ptrdiff_t>(at), static_cast<std::byte>(rng() & 0xff));
    }
    try {
      const NpyArray a = parse_npy_f32(f, "fuzz.npy");
      std::uint64_t n = 1;
      for (auto d : a.shape) n *= static_cast<std::uint64_t>(d);
      ASSERT_EQ(n, a.data.size());
      ++accepted;
    } catch (const InitError& e) {
      ASSERT_EQ(std::string(e.what()).rfind("npy 'fuzz.npy': ", 0), 0u) << e.what();
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 10000);
  EXPECT_GT(accepted, 100);  // e.g. flips in the data or the padding
}

class TempDir {
 public:
  TempDir()
      : path_(std::filesystem::temp_directory_path() /
              ("gendp_npy_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

std::string load_error(const std::string& path, int s, int d) {
  try {
    load_reference_descriptors(path, s, d);
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

TEST(ReferenceDescriptors, LoadsTheAuthorsLayoutAndChecksShape) {
  TempDir dir;
  ReferenceDescriptors d{3, 8, std::vector<float>(24)};
  for (int i = 0; i < 24; ++i) d.data[i] = 0.5f * i - 3;
  const std::string mug = dir.file("mug.npy");
  save_reference_descriptors(mug, d);
  const ReferenceDescriptors back = load_reference_descriptors(mug, 3, 8);
  EXPECT_EQ(back.count, 3);
  EXPECT_EQ(back.dim, 8);
  EXPECT_EQ(back.data, d.data);
  EXPECT_NE(load_error(mug, 1, 8).find(
                "shape (3, 8), the config expects (num_semantic = 1, feature_dim = 8)"),
            std::string::npos);
  EXPECT_NE(load_error(mug, 3, 1024).find("feature_dim = 1024"), std::string::npos);
  const std::string flat = dir.file("flat.npy");
  const std::int64_t s1[1] = {24};
  write_npy_f32(flat, s1, d.data);
  EXPECT_NE(load_error(flat, 3, 8).find("'" + flat + "': expected a 2-D (S, D) array"),
            std::string::npos);
  const std::string f64 = dir.file("f64.npy");
  {
    std::ofstream o(f64, std::ios::binary);
    o << numpy_file("{'descr': '<f8', 'fortran_order': False, 'shape': (3, 8), }",
                    std::string(192, '\0'));
  }
  EXPECT_NE(load_error(f64, 3, 8).find("npy '" + f64 + "': dtype '<f8'"), std::string::npos);
  d.data[9] = std::numeric_limits<float>::infinity();
  save_reference_descriptors(mug, d);
  EXPECT_NE(load_error(mug, 3, 8).find("descriptor 1 has a non-finite value at 1"),
            std::string::npos);
}

struct Images {
  Images(int n, int h, int w) : h(h), w(w), pixels(n, std::vector<std::uint8_t>(h * w * 3, 0)) {}
  void fill(int i, int y0, int x0, int size, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    for (int y = y0; y < y0 + size; ++y)
      for (int x = x0; x < x0 + size; ++x) {
        std::uint8_t* p = &pixels[i][(y * w + x) * 3];
        p[0] = r;
        p[1] = g;
        p[2] = b;
      }
  }
  std::vector<ColorImageView> views() const {
    std::vector<ColorImageView> v;
    for (const auto& p : pixels) v.push_back({p.data(), h, w});
    return v;
  }
  int h, w;
  std::vector<std::vector<std::uint8_t>> pixels;
};

TEST(ReferenceDescriptors, AveragesThePatchUnderEachClick) {
  // 4 reference images 40x40 on a 4x4 grid (10-pixel patches); descriptor 0 clicks a
  // coloured patch in each image, descriptor 1 a black one.
  const int dim = 6;
  ColorPoolBackbone backbone({40, 40, 4, 4, dim});
  Images im(4, 40, 40);
  const std::uint8_t colours[4][3] = {{200, 0, 0}, {100, 50, 0}, {0, 250, 10}, {60, 60, 60}};
  const int patch[4][2] = {{1, 2}, {3, 0}, {0, 0}, {2, 3}};  // (row, col)
  for (int i = 0; i < 4; ++i) {
    im.fill(i, patch[i][0] * 10, patch[i][1] * 10, 10, colours[i][0], colours[i][1], colours[i][2]);
  }
  std::vector<std::vector<DescriptorClick>> clicks(2);
  for (int i = 0; i < 4; ++i) {
    clicks[0].push_back({i, patch[i][1] * 10 + 4.6, patch[i][0] * 10 + 9.9});
    clicks[1].push_back({i, 39.0 - 10 * (patch[i][1] == 3), 39.0 - 10 * (patch[i][0] == 3)});
  }
  const auto views = im.views();
  const ReferenceDescriptors d = compute_reference_descriptors(backbone, views, clicks);
  ASSERT_EQ(d.count, 2);
  ASSERT_EQ(d.dim, dim);
  double mean[3] = {0, 0, 0};
  for (int i = 0; i < 4; ++i)
    for (int c = 0; c < 3; ++c) mean[c] += (colours[i][c] / 255.0 - 0.5) / 4;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(d.data[c], mean[c], 1e-6);
  for (int k = 3; k < dim; ++k) {  // the fixed mix, by hand
    double want = 0;
    for (int c = 0; c < 3; ++c) {
      const unsigned long long h = (static_cast<unsigned long long>(k) * 3 + c) * 2654435761ull;
      want += (static_cast<double>(h % 1000) / 500.0 - 1.0) * mean[c];
    }
    EXPECT_NEAR(d.data[k], want, 1e-6);
  }
  // Descriptor 1 clicked black patches: the centred colour (-0.5, -0.5, -0.5), mixed.
  for (int k = 0; k < dim; ++k) {
    double want = k < 3 ? -0.5 : 0.0;
    for (int c = 0; k >= 3 && c < 3; ++c) {
      const unsigned long long h = (static_cast<unsigned long long>(k) * 3 + c) * 2654435761ull;
      want += (static_cast<double>(h % 1000) / 500.0 - 1.0) * -0.5;
    }
    EXPECT_NEAR(d.data[dim + k], want, 1e-6);
  }

  int row, col;
  patch_under_click(backbone.shape(), 9.99, 10.0, &row, &col);
  EXPECT_EQ(row, 1);
  EXPECT_EQ(col, 0);
}

TEST(ReferenceDescriptors, BadClicksAndImagesAreNamed) {
  ColorPoolBackbone backbone({40, 40, 4, 4, 3});
  Images im(2, 40, 40);
  const auto views = im.views();
  const auto err = [&](const std::vector<std::vector<DescriptorClick>>& c,
                       std::span<const ColorImageView> v) -> std::string {
    try {
      compute_reference_descriptors(backbone, v, c);
    } catch (const InitError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(err({{{0, 40.0, 3.0}}}, views).find("descriptor 0 click 0: pixel (40"),
            std::string::npos);
  EXPECT_NE(
      err({{{0, 1, 1}}, {{0, 1, 1}, {5, 1, 1}}}, views).find("descriptor 1 click 1: image 5 of 2"),
      std::string::npos);
  EXPECT_NE(err({{}}, views).find("descriptor 0 has no click"), std::string::npos);
  Images small(1, 30, 40);
  const auto sv = small.views();
  EXPECT_NE(err({{{0, 1, 1}}}, sv).find("image 0 is 30x40, the backbone takes 40x40"),
            std::string::npos);
}

TEST(ColorPoolBackbone, PoolsPatchesWithoutAllocatingAndChecksSizes) {
  ColorPoolBackbone backbone(default_backbone_shape(240, 320, 384));
  EXPECT_EQ(backbone.shape().grid_h, 24);
  EXPECT_EQ(backbone.shape().grid_w, 32);
  Images im(1, 240, 320);
  im.fill(0, 100, 150, 10, 255, 51, 102);  // exactly patch (10, 15)
  std::vector<float> grid(24 * 32 * 384, -1.0f);
  BackboneInput in;
  in.color = im.views()[0];
  test::AllocCounter allocs;
  ASSERT_TRUE(backbone.compute(in, {grid.data(), 24, 32, 384}).ok());
  EXPECT_EQ(allocs.allocations(), 0u);
  const float* f = &grid[(10 * 32 + 15) * 384];
  EXPECT_NEAR(f[0], 0.5f, 1e-6);  // centred: 255 / 255 - 0.5
  EXPECT_NEAR(f[1], -0.3f, 1e-6);
  EXPECT_NEAR(f[2], -0.1f, 1e-6);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(grid[k], -0.5f);  // black patch (0, 0)
  std::vector<float> again(grid.size());
  ASSERT_TRUE(backbone.compute(in, {again.data(), 24, 32, 384}).ok());
  EXPECT_EQ(again, grid);  // deterministic
  EXPECT_EQ(backbone.compute(in, {grid.data(), 24, 31, 384}).code, StepCode::kBadInput);
  in.color.width = 300;
  EXPECT_EQ(backbone.compute(in, {grid.data(), 24, 32, 384}).code, StepCode::kBadInput);
  EXPECT_THROW(ColorPoolBackbone({10, 10, 20, 2, 3}), InitError);
}

}  // namespace
}  // namespace gendp
