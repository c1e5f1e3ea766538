#include "train/scene_augmentation.h"

#include <cmath>

namespace gendp::train {

namespace {

double unit_interval(std::uint32_t w) {
  return (static_cast<double>(w) + 0.5) / 4294967296.0;  // (0, 1)
}

}  // namespace

PlanarMotion draw_planar_motion(std::span<const std::uint32_t, 3> words, double max_shift_m,
                                double max_yaw_rad) {
  PlanarMotion m;
  m.yaw = (2 * unit_interval(words[0]) - 1) * max_yaw_rad;
  m.dx = (2 * unit_interval(words[1]) - 1) * max_shift_m;
  m.dy = (2 * unit_interval(words[2]) - 1) * max_shift_m;
  return m;
}

void apply_planar_motion(const PlanarMotion& m, torch::Tensor& fields, torch::Tensor& actions,
                         int arms) {
  const float c = static_cast<float>(std::cos(m.yaw)), s = static_cast<float>(std::sin(m.yaw));
  const float dx = static_cast<float>(m.dx), dy = static_cast<float>(m.dy);
  auto turn = [&](float* x, float* y, bool shift) {
    const float nx = c * *x - s * *y, ny = s * *x + c * *y;
    *x = nx + (shift ? dx : 0.0f);
    *y = ny + (shift ? dy : 0.0f);
  };

  fields = fields.contiguous();
  const std::int64_t n = fields.size(-1), ch = fields.size(-2);
  const std::int64_t frames = fields.numel() / (n * ch);
  float* f = fields.data_ptr<float>();
  for (std::int64_t k = 0; k < frames; ++k) {
    float* x = f + k * ch * n;
    float* y = x + n;
    for (std::int64_t i = 0; i < n; ++i) turn(x + i, y + i, true);
  }

  actions = actions.contiguous();
  const std::int64_t a = actions.size(-1), rows = actions.numel() / a;
  float* p = actions.data_ptr<float>();
  for (std::int64_t r = 0; r < rows; ++r) {
    for (int arm = 0; arm < arms; ++arm) {
      float* b = p + r * a + arm * 10;
      turn(b + 0, b + 1, true);   // position
      turn(b + 3, b + 4, false);  // rotation, first column
      turn(b + 6, b + 7, false);  // second column
    }
  }
}

}  // namespace gendp::train
