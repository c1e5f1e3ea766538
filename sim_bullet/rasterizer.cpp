#include "sim_bullet/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <span>
#include <string>

#include "core/init_error.h"
#include "kernels/philox.h"

namespace gendp::sim {
namespace {

constexpr int kSubpixelBits = 8;
constexpr std::int64_t kSubpixel = 1 << kSubpixelBits;
constexpr double kGuardPx = 1024.0;

// Outcode bits: outside the near plane, then the four guard-band planes.
constexpr std::uint32_t kOutNear = 1, kOutXMin = 2, kOutXMax = 4, kOutYMin = 8, kOutYMax = 16;

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}

std::uint8_t to_u8(float v) {
  return static_cast<std::uint8_t>(std::min(255.0f, std::max(0.0f, v + 0.5f)));
}

struct ClipVertex {
  float p[3];
};

}  // namespace

void RasterizerConfig::validate() const {
  auto fail = [](const std::string& field, const char* rule) {
    throw InitError("rasterizer config: " + field + " " + rule);
  };
  if (height <= 0 || width <= 0) fail("height/width", "must be > 0");
  if (height > 8192 || width > 8192) fail("height/width", "must be <= 8192");
  if (!std::isfinite(near_m) || near_m <= 0) fail("near_m", "must be finite and > 0");
  if (!std::isfinite(max_depth_m) || max_depth_m <= near_m)
    fail("max_depth_m", "must be finite and > near_m");
  if (max_depth_m > 65.535) fail("max_depth_m", "must be <= 65.535 (uint16 mm)");
  const auto& n = depth_noise;
  if (!std::isfinite(n.sigma_base_m) || n.sigma_base_m < 0)
    fail("depth_noise.sigma_base_m", "must be finite and >= 0");
  if (!std::isfinite(n.sigma_quadratic) || n.sigma_quadratic < 0)
    fail("depth_noise.sigma_quadratic", "must be finite and >= 0");
  if (!(n.dropout >= 0 && n.dropout < 1)) fail("depth_noise.dropout", "must be in [0, 1)");
}

Rasterizer::Rasterizer(const RasterizerConfig& config) : config_(config) {
  config_.validate();
  h_ = config_.height;
  w_ = config_.width;
  const std::size_t n = std::size_t(h_) * w_;
  inv_z_.assign(n, 0.0f);
  tri_.assign(n, kNoTriangle);
  if (config_.depth_noise.enabled) {
    noise_normal_.assign(n, 0.0f);
    noise_u32_.assign(n, 0u);
  }
}

void Rasterizer::draw_triangle(const float* p0, const float* p1, const float* p2,
                               std::uint32_t gid) {
  const float* p[3] = {p0, p1, p2};
  double sx[3], sy[3], wz[3];
  std::int64_t X[3], Y[3];
  for (int i = 0; i < 3; ++i) {
    wz[i] = 1.0 / static_cast<double>(p[i][2]);
    sx[i] = fx_ * static_cast<double>(p[i][0]) * wz[i] + cx_;
    sy[i] = fy_ * static_cast<double>(p[i][1]) * wz[i] + cy_;
    X[i] = std::llround(sx[i] * kSubpixel);
    Y[i] = std::llround(sy[i] * kSubpixel);
  }
  std::int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
  if (area == 0) return;
  if (area < 0) {  // make every edge function positive inside
    std::swap(X[1], X[2]);
    std::swap(Y[1], Y[2]);
    std::swap(sx[1], sx[2]);
    std::swap(sy[1], sy[2]);
    std::swap(wz[1], wz[2]);
  }
  const std::int64_t min_x =
      std::max<std::int64_t>(0, -floor_div(-std::min({X[0], X[1], X[2]}), kSubpixel));  // ceil
  const std::int64_t max_x =
      std::min<std::int64_t>(w_ - 1, floor_div(std::max({X[0], X[1], X[2]}), kSubpixel));
  const std::int64_t min_y =
      std::max<std::int64_t>(0, -floor_div(-std::min({Y[0], Y[1], Y[2]}), kSubpixel));
  const std::int64_t max_y =
      std::min<std::int64_t>(h_ - 1, floor_div(std::max({Y[0], Y[1], Y[2]}), kSubpixel));
  if (min_x > max_x || min_y > max_y) return;

  // 1/z plane through the unsnapped projections (double), clamped to the vertex range.
  const double den = (sx[1] - sx[0]) * (sy[2] - sy[0]) - (sx[2] - sx[0]) * (sy[1] - sy[0]);
  double a = 0, b = 0, c = std::max({wz[0], wz[1], wz[2]});
  if (std::fabs(den) > 1e-12) {
    a = ((wz[1] - wz[0]) * (sy[2] - sy[0]) - (wz[2] - wz[0]) * (sy[1] - sy[0])) / den;
    b = ((sx[1] - sx[0]) * (wz[2] - wz[0]) - (sx[2] - sx[0]) * (wz[1] - wz[0])) / den;
    c = wz[0] - a * sx[0] - b * sy[0];
  }
  const double w_lo = std::min({wz[0], wz[1], wz[2]}), w_hi = std::max({wz[0], wz[1], wz[2]});

  // Edges (1->2), (2->0), (0->1); E_k >= 0 inside, top-left rule via a -1 bias.
  std::int64_t ex[3], ey[3], e_row[3];
  const int ea[3] = {1, 2, 0}, eb[3] = {2, 0, 1};
  const std::int64_t px0 = min_x * kSubpixel, py0 = min_y * kSubpixel;
  for (int k = 0; k < 3; ++k) {
    const std::int64_t dx = X[eb[k]] - X[ea[k]], dy = Y[eb[k]] - Y[ea[k]];
    const bool top_left = dy < 0 || (dy == 0 && dx > 0);
    ex[k] = -dy * kSubpixel;
    ey[k] = dx * kSubpixel;
    e_row[k] = dx * (py0 - Y[ea[k]]) - dy * (px0 - X[ea[k]]) + (top_left ? 0 : -1);
  }
  std::int64_t fragments = 0;
  for (std::int64_t y = min_y; y <= max_y; ++y) {
    std::int64_t e0 = e_row[0], e1 = e_row[1], e2 = e_row[2];
    const double w_row = c + b * static_cast<double>(y);
    float* zrow = inv_z_.data() + y * w_;
    std::uint32_t* trow = tri_.data() + y * w_;
    for (std::int64_t x = min_x; x <= max_x; ++x) {
      if ((e0 | e1 | e2) >= 0) {
        ++fragments;
        const double w = std::min(w_hi, std::max(w_lo, w_row + a * static_cast<double>(x)));
        const float wf = static_cast<float>(w);
        if (wf > zrow[x]) {
          zrow[x] = wf;
          trow[x] = gid;
        }
      }
      e0 += ex[0];
      e1 += ex[1];
      e2 += ex[2];
    }
    e_row[0] += ey[0];
    e_row[1] += ey[1];
    e_row[2] += ey[2];
  }
  ++stats_.rasterised;
  stats_.fragments += fragments;
}

void Rasterizer::render(const Scene& scene, const CameraModel& camera, const Lighting& lighting,
                        const RenderOutputs& out, std::uint64_t noise_stream) {
  if (camera.height != h_ || camera.width != w_)
    throw InitError("rasterizer: camera '" + camera.name + "' is " + std::to_string(camera.height) +
                    "x" + std::to_string(camera.width) + ", the rasterizer renders " +
                    std::to_string(h_) + "x" + std::to_string(w_));
  stats_ = {};
  fx_ = camera.intrinsics.fx;
  fy_ = camera.intrinsics.fy;
  cx_ = camera.intrinsics.cx;
  cy_ = camera.intrinsics.cy;
  guard_[0] = static_cast<float>((-kGuardPx - cx_) / fx_);
  guard_[1] = static_cast<float>((w_ - 1 + kGuardPx - cx_) / fx_);
  guard_[2] = static_cast<float>((-kGuardPx - cy_) / fy_);
  guard_[3] = static_cast<float>((h_ - 1 + kGuardPx - cy_) / fy_);
  const float near = static_cast<float>(config_.near_m);
  std::fill(inv_z_.begin(), inv_z_.end(), 0.0f);
  std::fill(tri_.begin(), tri_.end(), kNoTriangle);

  std::size_t total = 0;
  for (const auto& o : scene.objects)
    if (o.mesh) total += o.mesh->triangle_count();
  if (shade_.size() < total) shade_.resize(total);
  if (object_first_triangle_.size() < scene.objects.size()) {
    object_first_triangle_.resize(scene.objects.size());
    object_cam_to_local_.resize(scene.objects.size());
  }

  // Light direction in the camera frame.
  Vec3 l = lighting.direction_to_light;
  const double ln = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  if (ln > 0) l = {l[0] / ln, l[1] / ln, l[2] / ln};
  const Vec3 lc = camera.world_in_camera.rotate(l);
  const float lcf[3] = {static_cast<float>(lc[0]), static_cast<float>(lc[1]),
                        static_cast<float>(lc[2])};

  std::uint32_t first = 0;
  for (std::size_t oi = 0; oi < scene.objects.size(); ++oi) {
    const SceneObject& obj = scene.objects[oi];
    object_first_triangle_[oi] = first;
    if (!obj.mesh) continue;
    const TriangleMesh& mesh = *obj.mesh;
    const std::uint32_t obj_first = first;
    first += static_cast<std::uint32_t>(mesh.triangle_count());
    if (!obj.visible) continue;
    const RigidTransform to_cam = camera.world_in_camera * obj.pose;
    const RigidTransform to_local = to_cam.inverse();
    auto& inv = object_cam_to_local_[oi];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) inv[i * 4 + j] = static_cast<float>(to_local.r[i * 3 + j]);
      inv[i * 4 + 3] = static_cast<float>(to_local.t[i]);
    }
    float m[12];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m[i * 4 + j] = static_cast<float>(to_cam.r[i * 3 + j]);
      m[i * 4 + 3] = static_cast<float>(to_cam.t[i]);
    }
    if (cam_vertices_.size() < mesh.vertex_count()) cam_vertices_.resize(mesh.vertex_count());
    for (std::size_t vi = 0; vi < mesh.vertex_count(); ++vi) {
      const auto& p = mesh.positions[vi];
      CamVertex& v = cam_vertices_[vi];
      v.x = m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3];
      v.y = m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7];
      v.z = m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11];
      std::uint32_t oc = 0;
      // A non-finite vertex (a NaN pose) is outside every plane: its triangles are dropped.
      if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))) {
        v.outcode = kOutNear | kOutXMin | kOutXMax | kOutYMin | kOutYMax;
        continue;
      }
      if (v.z < near) oc |= kOutNear;
      if (v.x < guard_[0] * v.z) oc |= kOutXMin;
      if (v.x > guard_[1] * v.z) oc |= kOutXMax;
      if (v.y < guard_[2] * v.z) oc |= kOutYMin;
      if (v.y > guard_[3] * v.z) oc |= kOutYMax;
      v.outcode = oc;
    }
    for (std::size_t ti = 0; ti < mesh.triangle_count(); ++ti) {
      ++stats_.triangles_in;
      const auto& t = mesh.triangles[ti];
      const CamVertex& a = cam_vertices_[t[0]];
      const CamVertex& b = cam_vertices_[t[1]];
      const CamVertex& c = cam_vertices_[t[2]];
      if (a.outcode & b.outcode & c.outcode) {
        ++stats_.culled;
        continue;
      }
      const float e1[3] = {b.x - a.x, b.y - a.y, b.z - a.z};
      const float e2[3] = {c.x - a.x, c.y - a.y, c.z - a.z};
      const float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                          e1[0] * e2[1] - e1[1] * e2[0]};
      if (n[0] * a.x + n[1] * a.y + n[2] * a.z >= 0.0f) {  // back face (or edge-on)
        ++stats_.culled;
        continue;
      }
      const std::uint32_t gid = obj_first + static_cast<std::uint32_t>(ti);
      // Flat Lambert + ambient.
      const float nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      const float lambert = std::max(0.0f, (n[0] * lcf[0] + n[1] * lcf[1] + n[2] * lcf[2]) / nn);
      const Material& mat = mesh.materials[mesh.material[ti]];
      TriangleShade& s = shade_[gid];
      for (int k = 0; k < 3; ++k) {
        const float intensity = lighting.ambient[k] + lighting.light_colour[k] * lambert;
        s.base[k] = to_u8(mat.base[k] * intensity);
        s.secondary[k] = to_u8(mat.secondary[k] * intensity);
      }
      s.pattern = static_cast<std::uint8_t>(mat.pattern);
      s.scale = mat.scale;
      s.object = static_cast<std::uint16_t>(oi);
      const float pa[3] = {a.x, a.y, a.z}, pb[3] = {b.x, b.y, b.z}, pc[3] = {c.x, c.y, c.z};
      if ((a.outcode | b.outcode | c.outcode) == 0) {
        draw_triangle(pa, pb, pc, gid);
        continue;
      }
      // Sutherland-Hodgman against the near plane and the guard band, in 3D.
      ++stats_.clipped;
      ClipVertex buf_a[16], buf_b[16];
      int count = 3;
      for (int k = 0; k < 3; ++k)
        buf_a[0].p[k] = pa[k], buf_a[1].p[k] = pb[k], buf_a[2].p[k] = pc[k];
      ClipVertex* in = buf_a;
      ClipVertex* outv = buf_b;
      for (int plane = 0; plane < 5 && count >= 3; ++plane) {
        auto dist = [&](const ClipVertex& v) -> float {
          switch (plane) {
            case 0:
              return v.p[2] - near;
            case 1:
              return v.p[0] - guard_[0] * v.p[2];
            case 2:
              return guard_[1] * v.p[2] - v.p[0];
            case 3:
              return v.p[1] - guard_[2] * v.p[2];
            default:
              return guard_[3] * v.p[2] - v.p[1];
          }
        };
        int n_out = 0;
        for (int i = 0; i < count; ++i) {
          const ClipVertex& cur = in[i];
          const ClipVertex& nxt = in[(i + 1) % count];
          const float dc = dist(cur), dn = dist(nxt);
          if (dc >= 0) outv[n_out++] = cur;
          if ((dc >= 0) != (dn >= 0)) {
            const float s_t = dc / (dc - dn);
            ClipVertex v;
            for (int k = 0; k < 3; ++k) v.p[k] = cur.p[k] + s_t * (nxt.p[k] - cur.p[k]);
            if (plane == 0) v.p[2] = std::max(v.p[2], near);
            outv[n_out++] = v;
          }
        }
        count = n_out;
        std::swap(in, outv);
      }
      for (int i = 1; i + 1 < count; ++i) draw_triangle(in[0].p, in[i].p, in[i + 1].p, gid);
    }
  }
  resolve(scene, camera, out);
  if (out.depth_mm && config_.depth_noise.enabled) apply_depth_noise(out.depth_mm, noise_stream);
}

void Rasterizer::resolve(const Scene& scene, const CameraModel& camera, const RenderOutputs& out) {
  (void)camera;
  const float max_depth = static_cast<float>(config_.max_depth_m);
  const float inv_fx = static_cast<float>(1.0 / fx_), inv_fy = static_cast<float>(1.0 / fy_);
  const float cxf = static_cast<float>(cx_), cyf = static_cast<float>(cy_);
  const auto bg = config_.background;
  std::int64_t hits = 0;
  for (int v = 0; v < h_; ++v) {
    for (int u = 0; u < w_; ++u) {
      const std::size_t i = std::size_t(v) * w_ + u;
      const std::uint32_t g = tri_[i];
      if (g == kNoTriangle) {
        if (out.rgb)
          out.rgb[i * 3 + 0] = bg[0], out.rgb[i * 3 + 1] = bg[1], out.rgb[i * 3 + 2] = bg[2];
        if (out.depth_mm) out.depth_mm[i] = 0;
        if (out.part) out.part[i] = 0;
        if (out.instance) out.instance[i] = 0;
        continue;
      }
      ++hits;
      const TriangleShade& s = shade_[g];
      const float z = 1.0f / inv_z_[i];
      const SceneObject& obj = scene.objects[s.object];
      if (out.depth_mm) {
        out.depth_mm[i] = z <= max_depth ? static_cast<std::uint16_t>(std::lround(z * 1000.0f))
                                         : std::uint16_t(0);
      }
      if (out.part) out.part[i] = obj.mesh->part[g - object_first_triangle_[s.object]];
      if (out.instance) out.instance[i] = obj.instance_label;
      if (!out.rgb) continue;
      bool second = false;
      if (s.pattern != static_cast<std::uint8_t>(Pattern::kSolid)) {
        const float pc[3] = {(static_cast<float>(u) - cxf) * inv_fx * z,
                             (static_cast<float>(v) - cyf) * inv_fy * z, z};
        const auto& m = object_cam_to_local_[s.object];
        float q[3];
        for (int k = 0; k < 3; ++k)
          q[k] =
              (m[k * 4 + 0] * pc[0] + m[k * 4 + 1] * pc[1] + m[k * 4 + 2] * pc[2] + m[k * 4 + 3]) /
              s.scale;
        switch (static_cast<Pattern>(s.pattern)) {
          case Pattern::kStripes:
            second = static_cast<std::int64_t>(std::floor(q[2])) & 1;
            break;
          case Pattern::kChecker:
            second = (static_cast<std::int64_t>(std::floor(q[0])) +
                      static_cast<std::int64_t>(std::floor(q[1])) +
                      static_cast<std::int64_t>(std::floor(q[2]))) &
                     1;
            break;
          case Pattern::kDots: {
            float d2 = 0;
            for (int k = 0; k < 3; ++k) {
              const float f = q[k] - std::floor(q[k]) - 0.5f;
              d2 += f * f;
            }
            second = d2 < 0.35f * 0.35f;
            break;
          }
          default:
            break;
        }
      }
      const auto& col = second ? s.secondary : s.base;
      out.rgb[i * 3 + 0] = col[0];
      out.rgb[i * 3 + 1] = col[1];
      out.rgb[i * 3 + 2] = col[2];
    }
  }
  stats_.pixels_hit = hits;
}

void Rasterizer::apply_depth_noise(std::uint16_t* depth_mm, std::uint64_t noise_stream) {
  const DepthNoiseConfig& n = config_.depth_noise;
  const std::size_t count = std::size_t(h_) * w_;
  kernels::philox_normal(n.seed, noise_stream * 2, 0,
                         std::span<float>(noise_normal_.data(), count));
  const bool drop = n.dropout > 0;
  if (drop)
    kernels::philox_uint32(n.seed, noise_stream * 2 + 1, 0,
                           std::span<std::uint32_t>(noise_u32_.data(), count));
  const auto threshold = static_cast<std::uint32_t>(n.dropout * 4294967296.0);
  const float max_mm = static_cast<float>(config_.max_depth_m * 1000.0);
  for (std::size_t i = 0; i < count; ++i) {
    if (depth_mm[i] == 0) continue;
    if (drop && noise_u32_[i] < threshold) {
      depth_mm[i] = 0;
      continue;
    }
    const float z = depth_mm[i] * 0.001f;
    const float sigma_mm = (n.sigma_base_m + n.sigma_quadratic * z * z) * 1000.0f;
    const float noisy = static_cast<float>(depth_mm[i]) + sigma_mm * noise_normal_[i];
    depth_mm[i] = (noisy >= 1.0f && noisy <= max_mm)
                      ? static_cast<std::uint16_t>(std::lround(noisy))
                      : std::uint16_t(0);
  }
}

}  // namespace gendp::sim
