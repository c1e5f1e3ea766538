#include "platform/episode_file.h"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <utility>

#include "core/init_error.h"

namespace gendp {
namespace {

// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), close_(o.close_) {}
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = std::exchange(o.id_, H5I_INVALID_HID);
    close_ = o.close_;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = H5I_INVALID_HID;
  }
  hid_t get() const { return id_; }
  hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

void quiet_hdf5() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

[[noreturn]] void fail(const std::string& path, const std::string& key, const std::string& what) {
  throw InitError(path + (key.empty() ? "" : ": " + key) + ": " + what);
}

std::string dims_text(const std::vector<hsize_t>& d) {
  std::string s = "(";
  for (std::size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
  return s + ")";
}

const char* kViewSuffixes[] = {"_color", "_depth", "_intrinsic", "_extrinsic"};

// Content hash of a dataset's native bytes, stored as the attribute kHashAttr by this writer
// and checked by the reader when present: HDF5's Fletcher-32 covers chunk bytes, but a
// flipped byte in a chunk-index entry can make a chunk read back as fill zeros without an
// error. Files from other writers carry no hash and are read without this check.
constexpr const char* kHashAttr = "gendp_content_hash";
constexpr const char* kProvenanceAttr = "gendp_provenance";

std::uint64_t content_hash(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint64_t h = 0xCBF29CE484222325ull ^ bytes;
  std::size_t i = 0;
  for (; i + 8 <= bytes; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, p + i, 8);
    h = (h ^ w) * 0x100000001B3ull;
    h ^= h >> 29;
  }
  for (; i < bytes; ++i) h = (h ^ p[i]) * 0x100000001B3ull;
  return h;
}

// ---- writing -------------------------------------------------------------------------

void write_dataset(const std::string& path, hid_t file, const std::string& key, hid_t file_type,
                   hid_t mem_type, const std::vector<hsize_t>& dims, const void* data, int gzip) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  std::vector<hsize_t> chunk = dims;
  chunk[0] = 1;  // one frame per chunk (spec §6)
  if (!space.ok() || !dcpl.ok() ||
      H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      H5Pset_deflate(dcpl.get(), static_cast<unsigned>(gzip)) < 0 ||
      H5Pset_fletcher32(dcpl.get()) < 0)
    fail(path, key, "cannot set up the dataset " + dims_text(dims));
  Handle ds(
      H5Dcreate2(file, key.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      H5Dclose);
  if (!ds.ok()) fail(path, key, "cannot create the dataset");
  if (H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    fail(path, key, "write failed (disk full?)");
  std::size_t n = H5Tget_size(mem_type);
  for (hsize_t d : dims) n *= d;
  const std::uint64_t h = content_hash(data, n);
  Handle scalar(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(
      H5Acreate2(ds.get(), kHashAttr, H5T_STD_U64LE, scalar.get(), H5P_DEFAULT, H5P_DEFAULT),
      H5Aclose);
  if (!attr.ok() || H5Awrite(attr.get(), H5T_NATIVE_UINT64, &h) < 0)
    fail(path, key, "cannot write the content hash");
}

// Verifies the writer's content hash over what was read (native bytes), if the file has one.
void check_hash(const std::string& path, const std::string& key, hid_t ds, const void* data,
                std::size_t bytes, bool native_matches_file) {
  if (H5Aexists(ds, kHashAttr) <= 0) return;
  if (!native_matches_file) fail(path, key, "hashed dataset has an unexpected dtype");
  Handle attr(H5Aopen(ds, kHashAttr, H5P_DEFAULT), H5Aclose);
  std::uint64_t stored = 0;
  if (!attr.ok() || H5Aread(attr.get(), H5T_NATIVE_UINT64, &stored) < 0)
    fail(path, key, "unreadable content hash (corrupt file?)");
  if (stored != content_hash(data, bytes)) fail(path, key, "content hash mismatch (corrupt file)");
}

Handle bool_enum_type() {
  Handle t(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
  const std::int8_t f = 0, tr = 1;
  H5Tenum_insert(t.get(), "FALSE", &f);
  H5Tenum_insert(t.get(), "TRUE", &tr);
  return t;
}

void write_file(const std::string& path, const std::string& tmp, const Episode& e, int gzip) {
  // HDF5 1.8+ file format: checksummed superblock and object headers, so corrupt metadata is
  // detected (chunk data has Fletcher-32); h5py and HDF5 >= 1.8 read it.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.ok() || H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST) < 0)
    fail(path, "", "cannot set up the file format");
  Handle file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  if (!file.ok()) fail(path, "", "cannot create " + tmp + " (folder not writable?)");
  for (const char* g : {"observations", "observations/images"}) {
    Handle grp(H5Gcreate2(file.get(), g, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!grp.ok()) fail(path, g, "cannot create the group");
  }
  const hsize_t T = static_cast<hsize_t>(e.frames);
  auto f64 = [&](const std::string& key, std::vector<hsize_t> dims, const std::vector<double>& v) {
    write_dataset(path, file.get(), key, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, v.data(), gzip);
  };
  const hsize_t a7 = 7 * static_cast<hsize_t>(e.arms);
  f64("cartesian_action", {T, a7}, e.cartesian_action);
  f64("joint_action", {T, hsize_t(e.joint_action_dim)}, e.joint_action);
  f64("observations/joint_pos", {T, hsize_t(e.joint_pos_dim)}, e.joint_pos);
  f64("observations/full_joint_pos", {T, hsize_t(e.full_joint_pos_dim)}, e.full_joint_pos);
  f64("observations/joint_vel", {T, hsize_t(e.joint_vel_dim)}, e.joint_vel);
  f64("observations/ee_pos", {T, a7}, e.ee_pos);
  f64("observations/ee_vel", {T, hsize_t(e.ee_vel_dim)}, e.ee_vel);
  if (e.arms == 1)
    f64("observations/robot_base_pose_in_world", {T, 4, 4}, e.robot_base_pose_in_world);
  else
    f64("observations/robot_base_pose_in_world", {T, hsize_t(e.arms), 4, 4},
        e.robot_base_pose_in_world);
  const hsize_t H = hsize_t(e.height), W = hsize_t(e.width);
  for (const EpisodeView& v : e.views) {
    const std::string base = "observations/images/" + v.name;
    write_dataset(path, file.get(), base + "_color", H5T_STD_U8LE, H5T_NATIVE_UINT8, {T, H, W, 3},
                  v.color.data(), gzip);
    write_dataset(path, file.get(), base + "_depth", H5T_STD_U16LE, H5T_NATIVE_UINT16, {T, H, W},
                  v.depth.data(), gzip);
    f64(base + "_intrinsic", {T, 3, 3}, v.intrinsic);
    f64(base + "_extrinsic", {T, 4, 4}, v.extrinsic);
    if (!v.part_labels.empty())
      write_dataset(path, file.get(), base + "_part_label", H5T_STD_U16LE, H5T_NATIVE_UINT16,
                    {T, H, W}, v.part_labels.data(), gzip);
    if (!v.instance_labels.empty())
      write_dataset(path, file.get(), base + "_instance_label", H5T_STD_U16LE, H5T_NATIVE_UINT16,
                    {T, H, W}, v.instance_labels.data(), gzip);
  }
  Handle scalar(H5Screate(H5S_SCALAR), H5Sclose);
  Handle btype = bool_enum_type();
  Handle attr(H5Acreate2(file.get(), "sim", btype.get(), scalar.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Aclose);
  const std::int8_t sim = e.sim ? 1 : 0;
  if (!attr.ok() || H5Awrite(attr.get(), btype.get(), &sim) < 0)
    fail(path, "sim", "cannot write the attribute");
  attr.reset();
  if (!e.provenance.empty()) {
    Handle stype(H5Tcopy(H5T_C_S1), H5Tclose);
    if (!stype.ok() || H5Tset_size(stype.get(), e.provenance.size()) < 0 ||
        H5Tset_strpad(stype.get(), H5T_STR_NULLPAD) < 0)
      fail(path, kProvenanceAttr, "cannot make the string type");
    Handle pattr(H5Acreate2(file.get(), kProvenanceAttr, stype.get(), scalar.get(), H5P_DEFAULT,
                            H5P_DEFAULT),
                 H5Aclose);
    if (!pattr.ok() || H5Awrite(pattr.get(), stype.get(), e.provenance.data()) < 0)
      fail(path, kProvenanceAttr, "cannot write the attribute");
  }
  if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) fail(path, "", "flush failed (disk full?)");
  if (H5Fclose(file.release()) < 0) fail(path, "", "close failed (disk full?)");
}

// ---- reading -------------------------------------------------------------------------

bool link_exists(hid_t file, const std::string& key) {
  // Check each path component so a missing group is not an HDF5 error.
  std::size_t pos = 0;
  while (true) {
    pos = key.find('/', pos + 1);
    const std::string prefix = key.substr(0, pos);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

struct DatasetInfo {
  Handle ds;
  H5T_class_t cls = H5T_NO_CLASS;
  std::size_t size = 0;
  H5T_sign_t sign = H5T_SGN_ERROR;
  std::vector<hsize_t> dims;
};

DatasetInfo open_dataset(const std::string& path, hid_t file, const std::string& key) {
  if (!link_exists(file, key)) fail(path, key, "missing key");
  DatasetInfo info;
  info.ds = Handle(H5Dopen2(file, key.c_str(), H5P_DEFAULT), H5Dclose);
  if (!info.ds.ok()) fail(path, key, "not a dataset or unreadable (corrupt file?)");
  Handle type(H5Dget_type(info.ds.get()), H5Tclose);
  Handle space(H5Dget_space(info.ds.get()), H5Sclose);
  if (!type.ok() || !space.ok()) fail(path, key, "unreadable type or shape (corrupt file?)");
  info.cls = H5Tget_class(type.get());
  info.size = H5Tget_size(type.get());
  if (info.cls == H5T_INTEGER) info.sign = H5Tget_sign(type.get());
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 8) fail(path, key, "bad rank " + std::to_string(rank));
  info.dims.resize(rank);
  H5Sget_simple_extent_dims(space.get(), info.dims.data(), nullptr);
  // A chunked dataset whose chunk index lost an entry reads that chunk as fill zeros without
  // an error: require every chunk to be stored (one per frame in this layout; contiguous
  // datasets from other writers have no chunk index and are taken as they are).
  Handle dcpl(H5Dget_create_plist(info.ds.get()), H5Pclose);
  if (!dcpl.ok()) fail(path, key, "unreadable storage layout (corrupt file?)");
  if (H5Pget_layout(dcpl.get()) == H5D_CHUNKED) {
    std::vector<hsize_t> chunk(rank);
    if (H5Pget_chunk(dcpl.get(), rank, chunk.data()) != rank)
      fail(path, key, "unreadable chunk shape (corrupt file?)");
    hsize_t expected = 1;
    for (int i = 0; i < rank; ++i) {
      if (chunk[i] == 0) fail(path, key, "zero chunk size (corrupt file?)");
      expected *= (info.dims[i] + chunk[i] - 1) / chunk[i];
    }
    hsize_t stored = 0;
    // (HDF5 1.10 mishandles H5S_ALL here; its documented workaround is the dataset's space.)
    if (H5Dget_num_chunks(info.ds.get(), space.get(), &stored) < 0 || stored != expected)
      fail(path, key,
           "only " + std::to_string(stored) + " of " + std::to_string(expected) +
               " chunks stored (truncated or corrupt file)");
  }
  return info;
}

// Checks dims against `want` (a -1 entry takes whatever is there, and is reported back).
void expect_dims(const std::string& path, const std::string& key, const DatasetInfo& info,
                 std::vector<long long>& want) {
  bool ok = info.dims.size() == want.size();
  for (std::size_t i = 0; ok && i < want.size(); ++i)
    if (want[i] >= 0 && static_cast<long long>(info.dims[i]) != want[i]) ok = false;
  if (!ok) {
    std::string w = "(";
    for (std::size_t i = 0; i < want.size(); ++i)
      w += (i ? ", " : "") + (want[i] < 0 ? std::string("?") : std::to_string(want[i]));
    fail(path, key, "shape " + dims_text(info.dims) + ", expected " + w + ")");
  }
  for (std::size_t i = 0; i < want.size(); ++i) want[i] = static_cast<long long>(info.dims[i]);
}

std::size_t element_count(const std::vector<hsize_t>& d) {
  std::size_t n = 1;
  for (auto x : d) {
    if (x > (std::size_t(1) << 34) / std::max<std::size_t>(n, 1)) return 0;  // absurd sizes
    n *= x;
  }
  return n;
}

std::vector<double> read_f64(const std::string& path, hid_t file, const std::string& key,
                             std::vector<long long> want, std::vector<long long>* got = nullptr) {
  DatasetInfo info = open_dataset(path, file, key);
  if (info.cls != H5T_FLOAT || (info.size != 4 && info.size != 8))
    fail(path, key, "dtype must be float64 (or float32)");
  expect_dims(path, key, info, want);
  if (got) *got = want;
  const std::size_t n = element_count(info.dims);
  if (n == 0 && !info.dims.empty() && info.dims[0] != 0) fail(path, key, "implausible size");
  std::vector<double> out(n);
  if (n && H5Dread(info.ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail(path, key, "read failed (corrupt data or checksum mismatch)");
  check_hash(path, key, info.ds.get(), out.data(), n * sizeof(double), info.size == 8);
  return out;
}

template <typename T>
std::vector<T> read_uint(const std::string& path, hid_t file, const std::string& key,
                         std::vector<long long> want, hid_t mem_type, const char* dtype) {
  DatasetInfo info = open_dataset(path, file, key);
  if (info.cls != H5T_INTEGER || info.size != sizeof(T) || info.sign != H5T_SGN_NONE)
    fail(path, key, std::string("dtype must be ") + dtype);
  expect_dims(path, key, info, want);
  const std::size_t n = element_count(info.dims);
  if (n == 0) fail(path, key, "empty or implausible size");
  std::vector<T> out(n);
  if (H5Dread(info.ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    fail(path, key, "read failed (corrupt data or checksum mismatch)");
  check_hash(path, key, info.ds.get(), out.data(), n * sizeof(T), true);
  return out;
}

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

bool read_sim(const std::string& path, hid_t file) {
  if (H5Aexists(file, "sim") <= 0) fail(path, "sim", "missing attribute");
  Handle attr(H5Aopen(file, "sim", H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) fail(path, "sim", "unreadable attribute");
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!type.ok() || !space.ok() || H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(path, "sim", "must be one boolean");
  const H5T_class_t cls = H5Tget_class(type.get());
  if ((cls != H5T_ENUM && cls != H5T_INTEGER) || H5Tget_size(type.get()) > 8)
    fail(path, "sim", "must be a boolean (enum or integer)");
  std::int64_t v = 0;
  if (cls == H5T_ENUM) {
    unsigned char buf[8] = {};
    if (H5Aread(attr.get(), type.get(), buf) < 0) fail(path, "sim", "read failed");
    v = buf[0];
  } else if (H5Aread(attr.get(), H5T_NATIVE_INT64, &v) < 0) {
    fail(path, "sim", "read failed");
  }
  if (v != 0 && v != 1) fail(path, "sim", "must be 0 or 1, found " + std::to_string(v));
  return v == 1;
}

// The optional root string attribute kProvenanceAttr; empty when absent.
std::string read_provenance(const std::string& path, hid_t file) {
  if (H5Aexists(file, kProvenanceAttr) <= 0) return {};
  Handle attr(H5Aopen(file, kProvenanceAttr, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) fail(path, kProvenanceAttr, "unreadable attribute");
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (!type.ok() || !space.ok() || H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(path, kProvenanceAttr, "must be one string");
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0)
    fail(path, kProvenanceAttr, "must be a fixed-length string");
  const std::size_t n = H5Tget_size(type.get());
  if (n == 0 || n > kMaxProvenanceBytes)
    fail(path, kProvenanceAttr,
         "has " + std::to_string(n) + " bytes, at most " + std::to_string(kMaxProvenanceBytes));
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!mem.ok() || H5Tset_size(mem.get(), n) < 0 || H5Tset_strpad(mem.get(), H5T_STR_NULLPAD) < 0)
    fail(path, kProvenanceAttr, "cannot make the string type");
  std::string out(n, '\0');
  if (H5Aread(attr.get(), mem.get(), out.data()) < 0) fail(path, kProvenanceAttr, "read failed");
  out.resize(out.find('\0') == std::string::npos ? n : out.find('\0'));
  return out;
}

Handle open_for_reading(const std::string& path) {
  quiet_hdf5();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "", "no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) fail(path, "", "not an HDF5 file (truncated or corrupt?)");
  // Strong close: closing the file also closes anything a failed read left open, so a later
  // open of the same path never shares stale cached state with this one.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  if (!fapl.ok() || H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG) < 0)
    fail(path, "", "cannot set up file access");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
  if (!file.ok()) fail(path, "", "cannot open as HDF5 (truncated or corrupt?)");
  return file;
}

}  // namespace

void Episode::validate(const std::string& what) const {
  auto need = [&](const char* field, std::size_t have, std::size_t want) {
    if (have != want)
      throw InitError(what + ": " + field + " has " + std::to_string(have) + " values, expected " +
                      std::to_string(want));
  };
  if (frames < 1) throw InitError(what + ": an episode needs at least one frame");
  if (arms < 1) throw InitError(what + ": arms must be >= 1");
  if (height < 1 || width < 1) throw InitError(what + ": image height/width must be >= 1");
  for (int d : {joint_action_dim, joint_pos_dim, full_joint_pos_dim, joint_vel_dim, ee_vel_dim})
    if (d < 1) throw InitError(what + ": every *_dim must be >= 1");
  if (views.empty()) throw InitError(what + ": an episode needs at least one view");
  const std::size_t T = static_cast<std::size_t>(frames);
  if (provenance.size() > kMaxProvenanceBytes)
    throw InitError(what + ": provenance has " + std::to_string(provenance.size()) +
                    " bytes, at most " + std::to_string(kMaxProvenanceBytes));
  if (provenance.find('\0') != std::string::npos)
    throw InitError(what + ": provenance contains a NUL byte");
  need("cartesian_action", cartesian_action.size(), T * 7 * arms);
  need("joint_action", joint_action.size(), T * joint_action_dim);
  need("observations/joint_pos", joint_pos.size(), T * joint_pos_dim);
  need("observations/full_joint_pos", full_joint_pos.size(), T * full_joint_pos_dim);
  need("observations/joint_vel", joint_vel.size(), T * joint_vel_dim);
  need("observations/ee_pos", ee_pos.size(), T * 7 * arms);
  need("observations/ee_vel", ee_vel.size(), T * ee_vel_dim);
  need("observations/robot_base_pose_in_world", robot_base_pose_in_world.size(), T * arms * 16);
  std::set<std::string> names;
  for (const EpisodeView& v : views) {
    if (v.name.empty() || v.name.find('/') != std::string::npos)
      throw InitError(what + ": view name '" + v.name + "' must be non-empty without '/'");
    if (!names.insert(v.name).second) throw InitError(what + ": view '" + v.name + "' twice");
    const std::size_t px = T * height * width;
    need((v.name + "_color").c_str(), v.color.size(), px * 3);
    need((v.name + "_depth").c_str(), v.depth.size(), px);
    need((v.name + "_intrinsic").c_str(), v.intrinsic.size(), T * 9);
    need((v.name + "_extrinsic").c_str(), v.extrinsic.size(), T * 16);
    if (!v.part_labels.empty()) need((v.name + "_part_label").c_str(), v.part_labels.size(), px);
    if (!v.instance_labels.empty())
      need((v.name + "_instance_label").c_str(), v.instance_labels.size(), px);
  }
}

const EpisodeView* Episode::view(const std::string& name) const {
  for (const EpisodeView& v : views)
    if (v.name == name) return &v;
  return nullptr;
}

std::string episode_path(const std::string& dir, std::int64_t k) {
  return (std::filesystem::path(dir) / ("episode_" + std::to_string(k) + ".hdf5")).string();
}

std::vector<std::string> list_episode_files(const std::string& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw InitError("episodes: '" + dir + "' is not a directory");
  static const std::regex kName(R"(episode_(\d+)\.hdf5)");
  std::vector<std::pair<std::int64_t, std::string>> found;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && std::regex_match(name, m, kName)) {
      found.emplace_back(std::stoll(m[1]), e.path().string());
    }
  }
  if (found.empty()) throw InitError("episodes: no episode_<k>.hdf5 files in '" + dir + "'");
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found) out.push_back(f.second);
  return out;
}

void write_episode(const std::string& path, const Episode& episode, int gzip_level) {
  quiet_hdf5();
  episode.validate(path);
  if (gzip_level < 0 || gzip_level > 9) fail(path, "", "gzip level must be in [0, 9]");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
    fail(path, "", "output folder " + parent.string() + " does not exist");
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  try {
    write_file(path, tmp, episode, gzip_level);
  } catch (...) {
    std::filesystem::remove(tmp, ec);
    throw;
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    fail(path, "", "cannot rename the finished temporary file into place");
  }
}

std::string read_episode_provenance(const std::string& path) {
  const Handle file = open_for_reading(path);
  return read_provenance(path, file.get());
}

Episode read_episode(const std::string& path, const std::vector<std::string>& required_views) {
  const Handle file = open_for_reading(path);
  const hid_t f = file.get();
  Episode e;
  std::vector<long long> got;
  e.cartesian_action = read_f64(path, f, "cartesian_action", {-1, -1}, &got);
  if (got[0] < 1) fail(path, "cartesian_action", "has no frames");
  if (got[1] < 7 || got[1] % 7 != 0) fail(path, "cartesian_action", "width must be 7 per arm");
  const long long T = got[0];
  e.frames = T;
  e.arms = static_cast<int>(got[1] / 7);
  auto frames_of = [&](const char* key, std::vector<long long> want, int* dim) {
    std::vector<long long> g;
    std::vector<double> v;
    try {
      v = read_f64(path, f, key, want, &g);
    } catch (const InitError&) {
      // Report a frame-count mismatch as such.
      DatasetInfo info = open_dataset(path, f, key);
      if (!info.dims.empty() && static_cast<long long>(info.dims[0]) != T)
        fail(path, key,
             "has " + std::to_string(info.dims[0]) + " frames, cartesian_action has " +
                 std::to_string(T));
      throw;
    }
    if (dim) *dim = static_cast<int>(g[1]);
    return v;
  };
  e.joint_action = frames_of("joint_action", {T, -1}, &e.joint_action_dim);
  e.joint_pos = frames_of("observations/joint_pos", {T, -1}, &e.joint_pos_dim);
  e.full_joint_pos = frames_of("observations/full_joint_pos", {T, -1}, &e.full_joint_pos_dim);
  e.joint_vel = frames_of("observations/joint_vel", {T, -1}, &e.joint_vel_dim);
  e.ee_pos = frames_of("observations/ee_pos", {T, 7LL * e.arms}, nullptr);
  e.ee_vel = frames_of("observations/ee_vel", {T, -1}, &e.ee_vel_dim);
  e.robot_base_pose_in_world =
      e.arms == 1 ? frames_of("observations/robot_base_pose_in_world", {T, 4, 4}, nullptr)
                  : frames_of("observations/robot_base_pose_in_world", {T, e.arms, 4, 4}, nullptr);
  for (int d :
       {e.joint_action_dim, e.joint_pos_dim, e.full_joint_pos_dim, e.joint_vel_dim, e.ee_vel_dim})
    if (d < 1) fail(path, "", "a per-frame vector dataset has width 0");

  // Views: every "<view>_<suffix>" under observations/images.
  if (!link_exists(f, "observations/images")) fail(path, "observations/images", "missing key");
  Handle images(H5Gopen2(f, "observations/images", H5P_DEFAULT), H5Gclose);
  if (!images.ok()) fail(path, "observations/images", "not a group (corrupt file?)");
  std::vector<std::string> names;
  if (H5Literate(images.get(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect_name, &names) < 0)
    fail(path, "observations/images", "cannot list (corrupt file?)");
  std::map<std::string, std::set<std::string>> views;  // view -> suffixes present
  for (const std::string& n : names)
    for (const char* s : kViewSuffixes) {
      const std::string suf = s;
      if (n.size() > suf.size() && n.compare(n.size() - suf.size(), suf.size(), suf) == 0)
        views[n.substr(0, n.size() - suf.size())].insert(suf);
    }
  if (views.empty()) fail(path, "observations/images", "no views");
  for (const std::string& r : required_views)
    if (!views.count(r))
      fail(path, "observations/images/" + r + "_color", "missing key (required view)");
  long long H = -1, W = -1;
  for (const auto& [name, suffixes] : views) {
    const std::string base = "observations/images/" + name;
    for (const char* s : kViewSuffixes)
      if (!suffixes.count(s))
        fail(path, base + s, "missing key (view '" + name + "' is incomplete)");
    EpisodeView v;
    v.name = name;
    {
      DatasetInfo info = open_dataset(path, f, base + "_color");
      if (info.dims.size() == 4 && static_cast<long long>(info.dims[0]) != T)
        fail(path, base + "_color",
             "has " + std::to_string(info.dims[0]) + " frames, cartesian_action has " +
                 std::to_string(T));
    }
    std::vector<long long> cdims = {T, H, W, 3};
    {
      DatasetInfo info = open_dataset(path, f, base + "_color");
      expect_dims(path, base + "_color", info, cdims);
    }
    H = cdims[1];
    W = cdims[2];
    v.color =
        read_uint<std::uint8_t>(path, f, base + "_color", {T, H, W, 3}, H5T_NATIVE_UINT8, "uint8");
    v.depth =
        read_uint<std::uint16_t>(path, f, base + "_depth", {T, H, W}, H5T_NATIVE_UINT16, "uint16");
    v.intrinsic = read_f64(path, f, base + "_intrinsic", {T, 3, 3});
    v.extrinsic = read_f64(path, f, base + "_extrinsic", {T, 4, 4});
    if (link_exists(f, base + "_part_label"))
      v.part_labels = read_uint<std::uint16_t>(path, f, base + "_part_label", {T, H, W},
                                               H5T_NATIVE_UINT16, "uint16");
    if (link_exists(f, base + "_instance_label"))
      v.instance_labels = read_uint<std::uint16_t>(path, f, base + "_instance_label", {T, H, W},
                                                   H5T_NATIVE_UINT16, "uint16");
    e.views.push_back(std::move(v));
  }
  e.height = static_cast<int>(H);
  e.width = static_cast<int>(W);
  e.sim = read_sim(path, f);
  e.provenance = read_provenance(path, f);
  e.validate(path);
  return e;
}

}  // namespace gendp
