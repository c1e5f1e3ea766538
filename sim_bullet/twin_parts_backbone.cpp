#include "sim_bullet/twin_parts_backbone.h"

#include <cmath>
#include <span>
#include <string>

#include "core/init_error.h"
#include "kernels/philox.h"
#include "sim_bullet/object_instance.h"

namespace gendp::sim {
namespace {

// Categories of the part ids (object_instance.h): mug, pencil, sharpener, tree, table,
// robot, background.
constexpr int kCategories = 7;
int category_of(int part) {
  if (part >= kPartMugBody && part <= kPartMugBottom) return 0;
  if (part >= kPartPencilTip && part <= kPartPencilEraser) return 1;
  if (part >= kPartSharpenerHole && part <= kPartSharpenerBody) return 2;
  if (part >= kPartTreeTrunk && part <= kPartTreeBase) return 3;
  if (part == kPartTable) return 4;
  if (part == kPartRobot) return 5;
  return 6;
}

// Streams of the embedding seed: one per table row.
constexpr std::uint64_t kCategoryStream = 1ull << 40, kPartStream = 2ull << 40,
                        kInstanceStream = 3ull << 40, kNoiseStream = 4ull << 40;

void unit_vector(std::uint64_t seed, std::uint64_t stream, float scale, float* out, int dim) {
  kernels::philox_normal_ref(seed, stream, 0, std::span<float>(out, dim));
  double s = 0;
  for (int k = 0; k < dim; ++k) s += double(out[k]) * out[k];
  const float inv = static_cast<float>(scale / std::sqrt(s));
  for (int k = 0; k < dim; ++k) out[k] *= inv;
}

std::uint64_t mix64(std::uint64_t x) {  // splitmix64 finaliser
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 31;
  return x;
}

}  // namespace

void TwinPartsConfig::validate() const {
  auto fail = [](const std::string& field, const char* rule) {
    throw InitError("twin-parts backbone config: " + field + " " + rule);
  };
  if (image_h <= 0 || image_w <= 0) fail("image_h/image_w", "must be > 0");
  if (grid_h < 0 || grid_w < 0) fail("grid_h/grid_w", "must be >= 0 (0 = H/10, W/10)");
  const int gh = grid_h ? grid_h : image_h / 10, gw = grid_w ? grid_w : image_w / 10;
  if (gh <= 0 || gw <= 0 || gh > image_h || gw > image_w)
    fail("grid_h/grid_w", "must be in [1, image size]");
  if (dim <= 0 || dim > 4096) fail("dim", "must be in [1, 4096]");
  for (float w : {w_category, w_part, w_instance, w_noise})
    if (!std::isfinite(w) || w < 0) fail("w_*", "weights must be finite and >= 0");
  if (!(w_part > 0)) fail("w_part", "must be > 0 (parts must be distinguishable)");
  if (max_instance_label <= 0 || max_instance_label > 65536)
    fail("max_instance_label", "must be in [1, 65536]");
  if (noise_bank <= 0 || noise_bank > 65536) fail("noise_bank", "must be in [1, 65536]");
}

TwinPartsBackbone::TwinPartsBackbone(const TwinPartsConfig& config) : config_(config) {
  config_.validate();
  const int gh = config_.grid_h ? config_.grid_h : config_.image_h / 10;
  const int gw = config_.grid_w ? config_.grid_w : config_.image_w / 10;
  shape_ = {config_.image_h, config_.image_w, gh, gw, config_.dim};
  const int d = config_.dim;
  const std::uint64_t seed = config_.embedding_seed;
  category_.resize(std::size_t(kCategories) * d);
  for (int c = 0; c < kCategories; ++c)
    unit_vector(seed, kCategoryStream + c, config_.w_category, &category_[std::size_t(c) * d], d);
  part_.resize(std::size_t(kPartCount) * d);
  for (int p = 0; p < kPartCount; ++p) {
    float* row = &part_[std::size_t(p) * d];
    unit_vector(seed, kPartStream + p, config_.w_part, row, d);
    const float* cat = &category_[std::size_t(category_of(p)) * d];
    for (int k = 0; k < d; ++k) row[k] += cat[k];
  }
  instance_.resize(std::size_t(config_.max_instance_label) * d);
  for (int i = 0; i < config_.max_instance_label; ++i)
    unit_vector(seed, kInstanceStream + i, config_.w_instance, &instance_[std::size_t(i) * d], d);
  noise_.resize(std::size_t(config_.noise_bank) * d);
  for (int i = 0; i < config_.noise_bank; ++i)
    unit_vector(seed, kNoiseStream + i, config_.w_noise / std::sqrt(2.0f),
                &noise_[std::size_t(i) * d], d);
  // Largest cell: ceil of the pixel ranges.
  const int cell_h = (config_.image_h + gh - 1) / gh + 1,
            cell_w = (config_.image_w + gw - 1) / gw + 1;
  bins_.resize(std::size_t(cell_h) * cell_w);
}

StepStatus TwinPartsBackbone::pixel_descriptor(std::uint16_t part, std::uint16_t instance,
                                               float* out) const {
  if (part >= kPartCount || instance >= config_.max_instance_label)
    return {StepCode::kBadInput, "twin-parts: label outside the embedding tables"};
  const int d = config_.dim;
  const float* p = &part_[std::size_t(part) * d];
  const float* q = &instance_[std::size_t(instance) * d];
  for (int k = 0; k < d; ++k) out[k] = p[k] + q[k];
  return StepStatus::success();
}

StepStatus TwinPartsBackbone::part_reference(std::uint16_t part, const std::uint16_t* instances,
                                             int count, float* out) const {
  if (count <= 0 || !instances)
    return {StepCode::kBadInput, "twin-parts: no instances for a reference"};
  const int d = config_.dim;
  for (int k = 0; k < d; ++k) out[k] = 0.0f;
  for (int i = 0; i < count; ++i) {
    if (part >= kPartCount || instances[i] >= config_.max_instance_label)
      return {StepCode::kBadInput, "twin-parts: label outside the embedding tables"};
    const float* p = &part_[std::size_t(part) * d];
    const float* q = &instance_[std::size_t(instances[i]) * d];
    for (int k = 0; k < d; ++k) out[k] += (p[k] + q[k]) / static_cast<float>(count);
  }
  return StepStatus::success();
}

StepStatus TwinPartsBackbone::compute(const BackboneInput& in, FeatureGridSpan out) {
  const int H = shape_.image_h, W = shape_.image_w, gh = shape_.grid_h, gw = shape_.grid_w;
  const int d = shape_.dim;
  if (!in.part_labels.labels || !in.instance_labels.labels)
    return {StepCode::kMissingView, "twin-parts: part and instance label images are required"};
  if (in.part_labels.height != H || in.part_labels.width != W || in.instance_labels.height != H ||
      in.instance_labels.width != W)
    return {StepCode::kBadInput, "twin-parts: label image size differs from the config"};
  if (in.color.rgb && (in.color.height != H || in.color.width != W))
    return {StepCode::kBadInput, "twin-parts: colour image size differs from the config"};
  if (!out.data || out.h != gh || out.w != gw || out.dim != d)
    return {StepCode::kBadInput, "twin-parts: output grid shape differs from shape()"};
  const std::uint16_t* parts = in.part_labels.labels;
  const std::uint16_t* insts = in.instance_labels.labels;
  const auto max_inst = static_cast<std::uint32_t>(config_.max_instance_label);
  for (int gy = 0; gy < gh; ++gy) {
    const int y0 = gy * H / gh, y1 = (gy + 1) * H / gh;
    for (int gx = 0; gx < gw; ++gx) {
      const int x0 = gx * W / gw, x1 = (gx + 1) * W / gw;
      std::size_t nbins = 0, last = 0;
      std::uint64_t h =
          mix64((static_cast<std::uint64_t>(in.view_index) << 32) ^
                (static_cast<std::uint64_t>(gy) << 16) ^ static_cast<std::uint64_t>(gx));
      for (int y = y0; y < y1; ++y) {
        const std::size_t row = std::size_t(y) * W;
        for (int x = x0; x < x1; ++x) {
          const std::uint16_t p = parts[row + x], q = insts[row + x];
          if (p >= kPartCount || q >= max_inst)
            return {StepCode::kBadInput, "twin-parts: label outside the embedding tables"};
          if (nbins && bins_[last].part == p && bins_[last].instance == q) {
            ++bins_[last].count;
          } else {
            std::size_t b = 0;
            while (b < nbins && !(bins_[b].part == p && bins_[b].instance == q)) ++b;
            if (b == nbins) bins_[nbins++] = {p, q, 0};
            ++bins_[b].count;
            last = b;
          }
        }
        if (in.color.rgb) {
          const std::uint8_t* c = in.color.rgb + (row + x0) * 3;
          for (int k = 0; k < (x1 - x0) * 3; ++k) h = h * 0x100000001B3ull + c[k];
        }
      }
      float* f = out.data + (std::size_t(gy) * gw + gx) * d;
      const float inv = 1.0f / static_cast<float>((y1 - y0) * (x1 - x0));
      h = mix64(h);
      const float* n0 = &noise_[std::size_t(h % config_.noise_bank) * d];
      const float* n1 = &noise_[std::size_t((h >> 32) % config_.noise_bank) * d];
      for (int k = 0; k < d; ++k) f[k] = n0[k] + n1[k];
      for (std::size_t b = 0; b < nbins; ++b) {
        const float wgt = static_cast<float>(bins_[b].count) * inv;
        const float* pp = &part_[std::size_t(bins_[b].part) * d];
        const float* qq = &instance_[std::size_t(bins_[b].instance) * d];
        for (int k = 0; k < d; ++k) f[k] += wgt * (pp[k] + qq[k]);
      }
    }
  }
  return StepStatus::success();
}

}  // namespace gendp::sim
