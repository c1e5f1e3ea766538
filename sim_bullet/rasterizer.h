#pragma once
// Deterministic CPU rasteriser of the twin's scene: RGB (uint8), depth (uint16 mm), part and
// instance labels (uint16) per pixel, for one pinhole camera (sim_bullet/camera_rig.h).
//
// Pipeline (single thread, fixed order, so a render is a pure function of its inputs and
// bit-identical run to run):
//  1. Vertices -> camera frame (float, 3 x 4 per object). Triangles facing away from the
//     camera (dot(normal, vertex) >= 0 in the camera frame) are culled, and so are triangles
//     with a non-finite vertex (a NaN pose draws nothing instead of undefined behaviour).
//  2. Triangles crossing the near plane (z = near_m) or a guard band 1024 px outside the image
//     are clipped in 3D (Sutherland-Hodgman) and fanned; the rest go straight through.
//  3. Coverage: vertices snapped to 1/256 px, integer edge functions (int64), top-left fill
//     rule, pixel centres at integer (u, v) as in u = fx x / z + cx. Adjacent triangles of a
//     closed mesh cover every pixel exactly once (no cracks, no double hits).
//  4. Depth test on 1/z, which is affine in (u, v) for a planar triangle: the plane is set
//     up in double from the unsnapped projection, so the depth at a pixel is the exact
//     camera z of the triangle along that pixel's ray up to float rounding (~1e-6 relative).
//     Ties keep the first triangle drawn (scene order, then triangle order).
//  5. Resolve per pixel: depth_mm = round(z * 1000) where z <= max_depth_m (else 0, and 0
//     where nothing is hit); flat Lambert + ambient colour per triangle, with the material's
//     pattern evaluated in object-local coordinates of the pixel's surface point.
//  6. Optional depth noise (seeded Philox, kernels/philox.h): z += sigma(z) * n with
//     sigma = sigma_base_m + sigma_quadratic * z^2, and dropout of a pixel to 0 with a fixed
//     probability; element i of stream `noise_stream` is pixel i, so the noise of a frame is
//     a pure function of (seed, noise_stream).
//
// Memory: the constructor allocates the frame-sized scratch; render() grows the per-vertex /
// per-triangle scratch only when a scene larger than any before is drawn (so steady-state
// renders of the same scene allocate nothing).
#include <array>
#include <cstdint>
#include <vector>

#include "sim_bullet/camera_rig.h"
#include "sim_bullet/triangle_mesh.h"

namespace gendp::sim {

struct Lighting {
  Vec3 direction_to_light = {0.35, 0.25, 1.0};  // world frame, normalised at render
  std::array<float, 3> light_colour = {0.75f, 0.75f, 0.75f};
  std::array<float, 3> ambient = {0.35f, 0.35f, 0.35f};
};

struct DepthNoiseConfig {
  bool enabled = false;
  std::uint64_t seed = 0;
  float sigma_base_m = 0.0005f;     // 0.5 mm
  float sigma_quadratic = 0.0015f;  // per m^2: 1.5 mm at 1 m
  float dropout = 0.0f;             // probability of a 0 reading, [0, 1)
};

struct RasterizerConfig {
  int height = 240, width = 320;
  double near_m = 0.05;
  double max_depth_m = 3.0;  // depth beyond it reads 0 (colour still drawn)
  std::array<std::uint8_t, 3> background = {0, 0, 0};
  DepthNoiseConfig depth_noise;
  // Throws InitError naming the field.
  void validate() const;
};

// Caller-owned outputs, row-major height x width (rgb: x 3). Any may be null (not written).
struct RenderOutputs {
  std::uint8_t* rgb = nullptr;
  std::uint16_t* depth_mm = nullptr;
  std::uint16_t* part = nullptr;
  std::uint16_t* instance = nullptr;
};

// An owning set of buffers of one view, for callers that do not keep their own.
struct RenderedView {
  int height = 0, width = 0;
  std::vector<std::uint8_t> rgb;
  std::vector<std::uint16_t> depth_mm, part, instance;
  RenderedView() = default;
  RenderedView(int h, int w)
      : height(h),
        width(w),
        rgb(std::size_t(h) * w * 3),
        depth_mm(std::size_t(h) * w),
        part(std::size_t(h) * w),
        instance(std::size_t(h) * w) {}
  RenderOutputs outputs() { return {rgb.data(), depth_mm.data(), part.data(), instance.data()}; }
};

class Rasterizer {
 public:
  explicit Rasterizer(const RasterizerConfig& config);

  // Renders `scene` seen by `camera` (whose size must equal the config's; InitError if not,
  // checked before any drawing). noise_stream selects the depth-noise stream (e.g.
  // frame_index * views + view_index). Meshes are assumed validated (TriangleMesh::validate).
  void render(const Scene& scene, const CameraModel& camera, const Lighting& lighting,
              const RenderOutputs& out, std::uint64_t noise_stream = 0);

  // Counts of the last render (for tests and benchmarks).
  struct Stats {
    std::int64_t triangles_in = 0, culled = 0, clipped = 0, rasterised = 0;
    std::int64_t fragments = 0;   // pixel centres that passed a coverage test (before depth)
    std::int64_t pixels_hit = 0;  // pixels showing a triangle after the depth test
  };
  const Stats& last_stats() const { return stats_; }
  const RasterizerConfig& config() const { return config_; }

 private:
  struct CamVertex {
    float x, y, z;
    std::uint32_t outcode;
  };
  struct TriangleShade {
    std::array<std::uint8_t, 3> base, secondary;
    std::uint8_t pattern;
    float scale;
    std::uint16_t object;
  };
  void draw_triangle(const float* p0, const float* p1, const float* p2, std::uint32_t gid);
  void resolve(const Scene& scene, const CameraModel& camera, const RenderOutputs& out);
  void apply_depth_noise(std::uint16_t* depth_mm, std::uint64_t noise_stream);

  RasterizerConfig config_;
  int w_ = 0, h_ = 0;
  // Per-frame camera constants.
  double fx_ = 1, fy_ = 1, cx_ = 0, cy_ = 0;
  float guard_[4] = {};                   // x/z min, x/z max, y/z min, y/z max of the guard band
  std::vector<float> inv_z_;              // h x w, 0 = empty
  std::vector<std::uint32_t> tri_;        // h x w, kNoTriangle = empty
  std::vector<float> noise_normal_;       // h x w
  std::vector<std::uint32_t> noise_u32_;  // h x w
  std::vector<CamVertex> cam_vertices_;   // per vertex of the current object
  std::vector<TriangleShade> shade_;      // per scene triangle (global index)
  std::vector<std::uint32_t> object_first_triangle_;
  std::vector<std::array<float, 12>> object_cam_to_local_;
  Stats stats_;
};

inline constexpr std::uint32_t kNoTriangle = 0xFFFFFFFFu;

}  // namespace gendp::sim
