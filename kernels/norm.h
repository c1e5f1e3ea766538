#pragma once
// Normalisation layers (PyTorch GroupNorm and LayerNorm, biased variance, for one batch item).
//
// GroupNorm: x (C, L) channel-major, split into `groups` groups of C/groups consecutive
// channels; each group (C/groups · L contiguous values) is normalised by its own mean and
// variance, then y[c, l] = (x[c, l] - mean_g) / sqrt(var_g + eps) · gamma[c] + beta[c].
// LayerNorm: x (T, D) rows; each row normalised over its D values, then · gamma[d] + beta[d].
//
// gamma / beta may be nullptr (affine = false: scale 1, shift 0), independently.
// y may be x itself (in place); any other overlap is not allowed.
//
// Edge cases (reference and optimised alike):
//   * group_norm: groups == 0 or C % groups != 0 is invalid -- returns false, touches nothing.
//   * C == 0 or L == 0 (group_norm), rows == 0 or dim == 0 (layer_norm): no-op, returns true.
//   * eps < 0 (or NaN) is invalid -- returns false. eps == 0 with a constant group/row gives
//     0/0 = NaN outputs, as PyTorch does.
//   * Non-finite inputs propagate NaN through the whole group/row (the mean is NaN).
//
// The references accumulate mean and variance in double (two passes); the optimised
// versions accumulate in float SIMD (two passes: mean, then Σ(x - mean)²), so they agree to
// ~1e-6 relative for unit-scale data (see tests/norm_test.cpp).
#include <cstddef>

namespace gendp::kernels {

inline constexpr float kGroupNormEps = 1e-5f;  // torch.nn.GroupNorm default
inline constexpr float kLayerNormEps = 1e-5f;  // torch.nn.LayerNorm default (DINOv2: 1e-6)

bool group_norm_ref(std::size_t groups, std::size_t channels, std::size_t length, const float* x,
                    const float* gamma, const float* beta, float* y, float eps = kGroupNormEps);
bool group_norm(std::size_t groups, std::size_t channels, std::size_t length, const float* x,
                const float* gamma, const float* beta, float* y, float eps = kGroupNormEps);

bool layer_norm_ref(std::size_t rows, std::size_t dim, const float* x, const float* gamma,
                    const float* beta, float* y, float eps = kLayerNormEps);
bool layer_norm(std::size_t rows, std::size_t dim, const float* x, const float* gamma,
                const float* beta, float* y, float eps = kLayerNormEps);

}  // namespace gendp::kernels
