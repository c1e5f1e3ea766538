#pragma once
// One demonstration episode in the authors' HDF5 layout (spec §6), written and read strictly.
//
// File `episode_<k>.hdf5`, every dataset gzip-compressed (level 4) with a Fletcher-32
// checksum, chunked one frame per chunk (chunk = (1, rest of the shape)):
//   cartesian_action                         (T, 7 * arms)   float64  xyz + Euler + gripper
//   joint_action                             (T, joint_action_dim) float64  (dof + 1)
//   observations/joint_pos                   (T, joint_pos_dim)     float64
//   observations/full_joint_pos              (T, full_joint_pos_dim) float64
//   observations/joint_vel                   (T, joint_vel_dim)     float64
//   observations/ee_pos                      (T, 7 * arms)   float64  xyz + Euler + gripper
//   observations/ee_vel                      (T, ee_vel_dim) float64
//   observations/robot_base_pose_in_world    (T, 4, 4) float64 for one arm, (T, arms, 4, 4)
//   observations/images/<view>_color         (T, H, W, 3) uint8 RGB
//   observations/images/<view>_depth         (T, H, W)    uint16 mm
//   observations/images/<view>_intrinsic     (T, 3, 3)    float64
//   observations/images/<view>_extrinsic     (T, 4, 4)    float64 world-in-camera
//   attribute `sim` on the file root: bool (h5py's enum {FALSE, TRUE} over int8)
// gendp's simulated episodes add, per view, the twin's rendered labels (optional; other
// readers ignore them, the `twin-parts` backbone needs them to recompute features):
//   observations/images/<view>_part_label      (T, H, W)    uint16
//   observations/images/<view>_instance_label  (T, H, W)    uint16
// gendp's writers add a root attribute `gendp_provenance` (one fixed-length ASCII string, at
// most kMaxProvenanceBytes): how the episode was made (for the twin's demonstrations the
// collect arguments, the seed, the twin's and the oracles' revisions), so that demonstrations
// from different twins or oracles are told apart after they are mixed into one folder. Optional
// on reading (empty when absent); present, it must be such a string.
// Each dataset also carries a uint64 attribute `gendp_content_hash` (a hash of its values)
// that the reader checks when present; other readers ignore it. The file uses the HDF5 1.8+
// format (checksummed metadata), readable by h5py.
// Any number of views (at least one) and arms (>= 1); all views share H x W.
//
// Writing goes to `<path>.tmp-<pid>` and is renamed onto `path` only after the file is
// complete and closed, so an interrupted writer never leaves a partial `episode_<k>.hdf5`.
// Reading validates every key, rank, shape, dtype and the frame count T against each other,
// and throws gendp::InitError naming the file and the key at fault (missing key, wrong dtype
// or shape, mismatched lengths, a view without one of its four datasets, a view listed in
// `required_views` that is absent, a truncated or corrupt file, a checksum failure).
// Numeric datasets stored as float32 are accepted and widened (files from other writers).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gendp {

struct EpisodeView {
  std::string name;                  // e.g. "left_bottom_view"
  std::vector<std::uint8_t> color;   // T * H * W * 3
  std::vector<std::uint16_t> depth;  // T * H * W
  std::vector<double> intrinsic;     // T * 9, row-major
  std::vector<double> extrinsic;     // T * 16, row-major world-in-camera
  // Simulated episodes only (empty otherwise): the twin's per-pixel labels, T * H * W each.
  std::vector<std::uint16_t> part_labels, instance_labels;
};

struct Episode {
  std::int64_t frames = 0;  // T
  int height = 0, width = 0;
  int arms = 1;
  int joint_action_dim = 0, joint_pos_dim = 0, full_joint_pos_dim = 0, joint_vel_dim = 0,
      ee_vel_dim = 0;
  bool sim = true;
  std::string provenance;  // `gendp_provenance`; empty: not recorded (then not written)
  std::vector<double> cartesian_action;          // T * 7 * arms
  std::vector<double> joint_action;              // T * joint_action_dim
  std::vector<double> joint_pos;                 // T * joint_pos_dim
  std::vector<double> full_joint_pos;            // T * full_joint_pos_dim
  std::vector<double> joint_vel;                 // T * joint_vel_dim
  std::vector<double> ee_pos;                    // T * 7 * arms
  std::vector<double> ee_vel;                    // T * ee_vel_dim
  std::vector<double> robot_base_pose_in_world;  // T * arms * 16
  std::vector<EpisodeView> views;

  // Throws InitError naming `what` and the field whose size does not match the dims.
  void validate(const std::string& what) const;
  const EpisodeView* view(const std::string& name) const;
};

inline constexpr std::size_t kMaxProvenanceBytes = 4096;

// "<dir>/episode_<k>.hdf5".
std::string episode_path(const std::string& dir, std::int64_t k);

// The episode_<k>.hdf5 files of `dir` (symlinks followed), ordered by k. InitError naming
// dir if it is missing or has none.
std::vector<std::string> list_episode_files(const std::string& dir);

// Writes atomically (see above). Throws InitError if the episode is inconsistent, or the
// folder is missing / not writable, naming the path.
void write_episode(const std::string& path, const Episode& episode, int gzip_level = 4);

// Only the root attribute `gendp_provenance` of an episode file (empty when absent), checked as
// read_episode checks it; InitError naming the file if it is not a readable HDF5 file.
std::string read_episode_provenance(const std::string& path);

// Reads and validates (see above). required_views: views that must be present (empty = any).
Episode read_episode(const std::string& path, const std::vector<std::string>& required_views = {});

}  // namespace gendp
