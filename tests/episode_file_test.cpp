#include "platform/episode_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/init_error.h"

namespace gendp {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    static int n = 0;
    path = fs::temp_directory_path() /
           ("gendp_episode_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// A small episode whose every value is distinct and derived from (dataset, index).
Episode make_episode(int frames, int arms, int views) {
  Episode e;
  e.frames = frames;
  e.height = 6;
  e.width = 8;
  e.arms = arms;
  e.joint_action_dim = 8 * arms;
  e.joint_pos_dim = 7 * arms;
  e.full_joint_pos_dim = 9 * arms;
  e.joint_vel_dim = 7 * arms;
  e.ee_vel_dim = 6 * arms;
  e.sim = true;
  // Written by every test file, so the truncation and byte-flip tests cover the attribute too.
  e.provenance = "gendp collect --task test; seed " + std::to_string(frames * 10 + arms);
  int seed = 0;
  auto fill = [&](std::vector<double>& v, std::size_t n) {
    ++seed;
    v.resize(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = seed * 1000.0 + i * 0.25 - 3.0;
  };
  const std::size_t T = frames;
  fill(e.cartesian_action, T * 7 * arms);
  fill(e.joint_action, T * e.joint_action_dim);
  fill(e.joint_pos, T * e.joint_pos_dim);
  fill(e.full_joint_pos, T * e.full_joint_pos_dim);
  fill(e.joint_vel, T * e.joint_vel_dim);
  fill(e.ee_pos, T * 7 * arms);
  fill(e.ee_vel, T * e.ee_vel_dim);
  fill(e.robot_base_pose_in_world, T * arms * 16);
  const char* names[] = {"left_bottom_view", "right_bottom_view", "left_top_view",
                         "right_top_view"};
  for (int v = 0; v < views; ++v) {
    EpisodeView view;
    view.name = names[v];
    const std::size_t px = T * e.height * e.width;
    view.color.resize(px * 3);
    for (std::size_t i = 0; i < view.color.size(); ++i)
      view.color[i] = static_cast<std::uint8_t>(i * 7 + v);
    view.depth.resize(px);
    for (std::size_t i = 0; i < px; ++i)
      view.depth[i] = static_cast<std::uint16_t>(i * 131 + v * 17);
    fill(view.intrinsic, T * 9);
    fill(view.extrinsic, T * 16);
    e.views.push_back(view);
  }
  return e;
}

void expect_same(const Episode& a, const Episode& b) {
  EXPECT_EQ(a.frames, b.frames);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.arms, b.arms);
  EXPECT_EQ(a.sim, b.sim);
  EXPECT_EQ(a.provenance, b.provenance);
  EXPECT_EQ(a.joint_action_dim, b.joint_action_dim);
  EXPECT_EQ(a.ee_vel_dim, b.ee_vel_dim);
  EXPECT_EQ(a.cartesian_action, b.cartesian_action);
  EXPECT_EQ(a.joint_action, b.joint_action);
  EXPECT_EQ(a.joint_pos, b.joint_pos);
  EXPECT_EQ(a.full_joint_pos, b.full_joint_pos);
  EXPECT_EQ(a.joint_vel, b.joint_vel);
  EXPECT_EQ(a.ee_pos, b.ee_pos);
  EXPECT_EQ(a.ee_vel, b.ee_vel);
  EXPECT_EQ(a.robot_base_pose_in_world, b.robot_base_pose_in_world);
  ASSERT_EQ(a.views.size(), b.views.size());
  for (const EpisodeView& v : a.views) {
    const EpisodeView* w = b.view(v.name);
    ASSERT_NE(w, nullptr) << v.name;
    EXPECT_EQ(v.color, w->color) << v.name;
    EXPECT_EQ(v.depth, w->depth) << v.name;
    EXPECT_EQ(v.intrinsic, w->intrinsic) << v.name;
    EXPECT_EQ(v.extrinsic, w->extrinsic) << v.name;
    EXPECT_EQ(v.part_labels, w->part_labels) << v.name;
    EXPECT_EQ(v.instance_labels, w->instance_labels) << v.name;
  }
}

std::string error_of(const std::string& path, const std::vector<std::string>& views = {}) {
  try {
    read_episode(path, views);
  } catch (const InitError& e) {
    return e.what();
  }
  return "";
}

TEST(EpisodeFile, RoundTripsOneAndTwoArmsAnyNumberOfViews) {
  TempDir dir;
  for (const auto& [arms, views] : {std::pair{1, 4}, std::pair{2, 1}, std::pair{1, 2}}) {
    const Episode e = make_episode(3, arms, views);
    const std::string path = episode_path(dir.path.string(), arms * 10 + views);
    write_episode(path, e);
    expect_same(e, read_episode(path));
  }
  // Only the finished files are left: no temporaries.
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir.path)) {
    ++files;
    EXPECT_EQ(entry.path().extension(), ".hdf5") << entry.path();
  }
  EXPECT_EQ(files, 3);
  EXPECT_EQ(fs::path(episode_path("/x", 7)).filename(), "episode_7.hdf5");
}

TEST(EpisodeFile, SimulatedLabelsRoundTripAndAreOptional) {
  TempDir dir;
  Episode e = make_episode(2, 1, 2);
  const std::size_t px = 2 * 6 * 8;
  e.views[0].part_labels.resize(px);
  e.views[0].instance_labels.resize(px);
  for (std::size_t i = 0; i < px; ++i) {
    e.views[0].part_labels[i] = static_cast<std::uint16_t>(i % 5);
    e.views[0].instance_labels[i] = static_cast<std::uint16_t>(100 + i % 3);
  }
  const std::string path = episode_path(dir.path.string(), 1);
  write_episode(path, e);
  const Episode back = read_episode(path);
  expect_same(e, back);
  EXPECT_TRUE(back.view("right_bottom_view")->part_labels.empty());  // absent = empty
  e.views[0].part_labels.pop_back();
  EXPECT_THROW(write_episode(episode_path(dir.path.string(), 2), e), InitError);
}

// gendp_provenance: written when set, absent (read as empty) otherwise; a malformed one or one
// the writer cannot store is an error naming it.
TEST(EpisodeFile, ProvenanceRoundTripsAndIsOptional) {
  TempDir dir;
  Episode e = make_episode(2, 1, 1);
  e.provenance = "gendp collect --task insert_pencil --split train; seed 7; twin revision 2";
  const std::string with = episode_path(dir.path.string(), 1);
  write_episode(with, e);
  EXPECT_EQ(read_episode(with).provenance, e.provenance);
  EXPECT_EQ(read_episode_provenance(with), e.provenance);

  e.provenance.clear();
  const std::string without = episode_path(dir.path.string(), 2);
  write_episode(without, e);
  const hid_t f = H5Fopen(without.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  EXPECT_EQ(H5Aexists(f, "gendp_provenance"), 0);
  H5Fclose(f);
  EXPECT_EQ(read_episode(without).provenance, "");
  EXPECT_EQ(read_episode_provenance(without), "");

  e.provenance = std::string(kMaxProvenanceBytes + 1, 'x');
  EXPECT_THROW(write_episode(episode_path(dir.path.string(), 3), e), InitError);
  e.provenance = std::string("a\0b", 3);
  EXPECT_THROW(write_episode(episode_path(dir.path.string(), 4), e), InitError);
}

TEST(EpisodeFile, LayoutIsTheAuthorsOneFramePerChunkGzip) {
  TempDir dir;
  const std::string path = episode_path(dir.path.string(), 0);
  write_episode(path, make_episode(4, 1, 2));
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const std::pair<const char*, std::vector<hsize_t>> expected[] = {
      {"cartesian_action", {4, 7}},
      {"joint_action", {4, 8}},
      {"observations/joint_pos", {4, 7}},
      {"observations/full_joint_pos", {4, 9}},
      {"observations/joint_vel", {4, 7}},
      {"observations/ee_pos", {4, 7}},
      {"observations/ee_vel", {4, 6}},
      {"observations/robot_base_pose_in_world", {4, 4, 4}},
      {"observations/images/left_bottom_view_color", {4, 6, 8, 3}},
      {"observations/images/left_bottom_view_depth", {4, 6, 8}},
      {"observations/images/left_bottom_view_intrinsic", {4, 3, 3}},
      {"observations/images/right_bottom_view_extrinsic", {4, 4, 4}}};
  for (const auto& [key, dims] : expected) {
    const hid_t ds = H5Dopen2(f, key, H5P_DEFAULT);
    ASSERT_GE(ds, 0) << key;
    const hid_t space = H5Dget_space(ds);
    std::vector<hsize_t> got(H5Sget_simple_extent_ndims(space));
    H5Sget_simple_extent_dims(space, got.data(), nullptr);
    EXPECT_EQ(got, dims) << key;
    const hid_t dcpl = H5Dget_create_plist(ds);
    EXPECT_EQ(H5Pget_layout(dcpl), H5D_CHUNKED) << key;
    std::vector<hsize_t> chunk(dims.size());
    H5Pget_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
    std::vector<hsize_t> want = dims;
    want[0] = 1;
    EXPECT_EQ(chunk, want) << key;
    bool deflate = false;
    for (int i = 0; i < H5Pget_nfilters(dcpl); ++i) {
      unsigned flags = 0;
      std::size_t n = 0;
      char name[64];
      if (H5Pget_filter2(dcpl, i, &flags, &n, nullptr, sizeof name, name, nullptr) ==
          H5Z_FILTER_DEFLATE)
        deflate = true;
    }
    EXPECT_TRUE(deflate) << key;
    const hid_t type = H5Dget_type(ds);
    const bool image = std::string(key).find("_color") != std::string::npos;
    const bool depth = std::string(key).find("_depth") != std::string::npos;
    EXPECT_EQ(H5Tget_class(type), (image || depth) ? H5T_INTEGER : H5T_FLOAT) << key;
    EXPECT_EQ(H5Tget_size(type), image ? 1u : depth ? 2u : 8u) << key;
    H5Tclose(type);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Dclose(ds);
  }
  EXPECT_GT(H5Aexists(f, "sim"), 0);
  H5Fclose(f);
}

TEST(EpisodeFile, WriterRejectsInconsistentEpisodesAndMissingFolders) {
  TempDir dir;
  Episode e = make_episode(2, 1, 1);
  e.joint_pos.pop_back();
  try {
    write_episode(episode_path(dir.path.string(), 0), e);
    FAIL();
  } catch (const InitError& x) {
    EXPECT_NE(std::string(x.what()).find("observations/joint_pos"), std::string::npos) << x.what();
  }
  e = make_episode(2, 1, 1);
  e.views[0].depth.resize(3);
  EXPECT_THROW(write_episode(episode_path(dir.path.string(), 0), e), InitError);
  e = make_episode(2, 1, 1);
  try {
    write_episode((dir.path / "no_such_dir" / "episode_0.hdf5").string(), e);
    FAIL();
  } catch (const InitError& x) {
    EXPECT_NE(std::string(x.what()).find("no_such_dir"), std::string::npos) << x.what();
  }
  EXPECT_TRUE(fs::is_empty(dir.path));
}

// Edits a written file with the HDF5 C API to make one specific defect.
void edit(const std::string& path, void (*fn)(hid_t)) {
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  fn(f);
  H5Fclose(f);
}

void put_f64(hid_t f, const char* key, std::vector<hsize_t> dims, hid_t type = H5T_IEEE_F64LE) {
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t ds = H5Dcreate2(f, key, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  std::size_t n = 1;
  for (auto d : dims) n *= d;
  std::vector<double> zeros(n, 0.0);
  H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, zeros.data());
  H5Dclose(ds);
  H5Sclose(space);
}

TEST(EpisodeFile, ReaderNamesTheFileAndTheKeyAtFault) {
  TempDir dir;
  const Episode good = make_episode(3, 1, 2);
  auto fresh = [&](int k) {
    const std::string p = episode_path(dir.path.string(), k);
    write_episode(p, good);
    return p;
  };
  auto expect = [](const std::string& msg, const std::string& path, const std::string& needle) {
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg << "  [wanted: " << needle << "]";
  };
  std::string p = fresh(1);
  edit(p, [](hid_t f) { H5Ldelete(f, "observations/joint_vel", H5P_DEFAULT); });
  expect(error_of(p), p, "observations/joint_vel: missing key");

  p = fresh(2);
  edit(p,
       [](hid_t f) { H5Ldelete(f, "observations/images/right_bottom_view_depth", H5P_DEFAULT); });
  expect(error_of(p), p,
         "right_bottom_view_depth: missing key (view 'right_bottom_view' is incomplete)");

  p = fresh(3);
  expect(error_of(p, {"left_bottom_view", "left_top_view"}), p,
         "left_top_view_color: missing key (required view)");
  EXPECT_EQ(error_of(p, {"left_bottom_view", "right_bottom_view"}), "");

  p = fresh(4);
  edit(p, [](hid_t f) {
    H5Ldelete(f, "observations/joint_pos", H5P_DEFAULT);
    put_f64(f, "observations/joint_pos", {4, 7});
  });
  expect(error_of(p), p, "observations/joint_pos: has 4 frames, cartesian_action has 3");

  p = fresh(5);
  edit(p, [](hid_t f) {
    H5Ldelete(f, "observations/ee_pos", H5P_DEFAULT);
    put_f64(f, "observations/ee_pos", {3, 7}, H5T_STD_I32LE);
  });
  expect(error_of(p), p, "observations/ee_pos: dtype must be float64");

  p = fresh(6);
  edit(p, [](hid_t f) {
    H5Ldelete(f, "observations/images/left_bottom_view_intrinsic", H5P_DEFAULT);
    put_f64(f, "observations/images/left_bottom_view_intrinsic", {3, 4, 4});
  });
  expect(error_of(p), p, "left_bottom_view_intrinsic: shape (3, 4, 4), expected (3, 3, 3)");

  p = fresh(7);
  edit(p, [](hid_t f) { H5Adelete(f, "sim"); });
  expect(error_of(p), p, "sim: missing attribute");

  p = fresh(9);
  edit(p, [](hid_t f) {
    H5Adelete(f, "gendp_provenance");
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a =
        H5Acreate2(f, "gendp_provenance", H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT);
    const std::int32_t v = 2;
    H5Awrite(a, H5T_NATIVE_INT32, &v);
    H5Aclose(a);
    H5Sclose(space);
  });
  expect(error_of(p), p, "gendp_provenance: must be a fixed-length string");
  try {
    read_episode_provenance(p);
    ADD_FAILURE() << "read_episode_provenance accepted an integer attribute";
  } catch (const InitError& e) {
    expect(e.what(), p, "gendp_provenance: must be a fixed-length string");
  }

  p = fresh(8);
  edit(p, [](hid_t f) {
    H5Ldelete(f, "observations/robot_base_pose_in_world", H5P_DEFAULT);
    put_f64(f, "observations/robot_base_pose_in_world", {3, 4, 4}, H5T_IEEE_F32LE);
  });
  EXPECT_EQ(error_of(p), "");  // float32 from other writers is accepted

  const std::string missing = (dir.path / "episode_99.hdf5").string();
  expect(error_of(missing), missing, "no such file");
  const std::string text = (dir.path / "episode_98.hdf5").string();
  std::ofstream(text) << "not hdf5";
  expect(error_of(text), text, "not an HDF5 file");
}

std::vector<char> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void spit(const std::string& p, const std::vector<char>& bytes, std::size_t n) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(n));
}

TEST(EpisodeFile, TruncatedFilesAreRejectedAtEveryOffset) {
  TempDir dir;
  const std::string p = episode_path(dir.path.string(), 0);
  write_episode(p, make_episode(3, 1, 2));
  const std::vector<char> bytes = slurp(p);
  const std::string cut = (dir.path / "episode_1.hdf5").string();
  int rejected = 0, tried = 0;
  for (std::size_t n = 0; n < bytes.size(); n += std::max<std::size_t>(1, bytes.size() / 97)) {
    spit(cut, bytes, n);
    ++tried;
    const std::string msg = error_of(cut);
    EXPECT_FALSE(msg.empty()) << "truncated at " << n << " of " << bytes.size() << " was accepted";
    if (!msg.empty()) {
      ++rejected;
      EXPECT_NE(msg.find(cut), std::string::npos) << msg;
    }
  }
  EXPECT_EQ(rejected, tried);
}

TEST(EpisodeFile, FlippedBytesAreDetectedOrHarmless) {
  TempDir dir;
  const std::string p = episode_path(dir.path.string(), 0);
  const Episode e = make_episode(3, 1, 2);
  write_episode(p, e);
  const std::vector<char> bytes = slurp(p);
  std::uint32_t state = 2024;
  int detected = 0, harmless = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<char> b = bytes;
    state = state * 1664525u + 1013904223u;
    const std::size_t at = state % b.size();
    b[at] = static_cast<char>(b[at] ^ (1 + (state >> 29)));
    const std::string bad = (dir.path / ("flipped_" + std::to_string(trial) + ".hdf5")).string();
    spit(bad, b, b.size());
    try {
      const Episode r = read_episode(bad);
      // Accepted: then the content must be exactly what was written (the flip hit unused
      // bytes), never silently changed data.
      expect_same(e, r);
      if (::testing::Test::HasFailure()) {
        ADD_FAILURE() << "flip at byte " << at << " changed data silently";
        return;
      }
      ++harmless;
    } catch (const InitError& x) {
      EXPECT_NE(std::string(x.what()).find(bad), std::string::npos) << x.what();
      ++detected;
    }
  }
  RecordProperty("flips_detected", detected);
  RecordProperty("flips_harmless", harmless);
  EXPECT_GT(detected, 40);  // the flips are not all in unused bytes
}

}  // namespace
}  // namespace gendp
