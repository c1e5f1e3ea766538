#include "kernels/image_resize.h"

#include <algorithm>
#include <cmath>

namespace gendp::kernels {

namespace {

double filter_value(ResampleFilter f, double x) {
  x = std::fabs(x);
  if (f == ResampleFilter::kTriangle) return x < 1.0 ? 1.0 - x : 0.0;
  constexpr double a = -0.5;
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1.0;
  if (x < 2.0) return ((a * x - 5.0 * a) * x + 8.0 * a) * x - 4.0 * a;
  return 0.0;
}

double filter_radius(ResampleFilter f) {
  return f == ResampleFilter::kTriangle ? 1.0 : 2.0;
}

struct Window {
  std::int64_t xmin = 0, xsize = 0;
  double center = 0.0, inv = 1.0;
};

Window window(std::size_t i, std::size_t in, std::size_t out, ResampleFilter f) {
  const double scale = static_cast<double>(in) / static_cast<double>(out);
  const double fs = std::max(scale, 1.0);
  const double support = filter_radius(f) * fs;
  Window w;
  w.center = scale * (static_cast<double>(i) + 0.5);
  w.inv = 1.0 / fs;
  w.xmin = std::max<std::int64_t>(static_cast<std::int64_t>(w.center - support + 0.5), 0);
  const std::int64_t xmax = std::min<std::int64_t>(
      static_cast<std::int64_t>(w.center + support + 0.5), static_cast<std::int64_t>(in));
  w.xsize = std::max<std::int64_t>(xmax - w.xmin, 0);
  return w;
}

// Normalised weights of one output sample, in double; returns the tap count.
std::int64_t weights_for(std::size_t i, std::size_t in, std::size_t out, ResampleFilter f,
                         double* w, std::int64_t* xmin) {
  const Window win = window(i, in, out, f);
  double total = 0.0;
  for (std::int64_t j = 0; j < win.xsize; ++j) {
    w[j] = filter_value(f, (static_cast<double>(j + win.xmin) - win.center + 0.5) * win.inv);
    total += w[j];
  }
  if (total != 0.0) {
    for (std::int64_t j = 0; j < win.xsize; ++j) w[j] /= total;
  }
  *xmin = win.xmin;
  return win.xsize;
}

bool axis_ok(const ResampleAxis& a) {
  return a.in > 0 && a.out > 0 && a.max_taps > 0 && a.start && a.count && a.weights;
}

}  // namespace

std::size_t resample_max_taps(std::size_t in, std::size_t out, ResampleFilter filter) {
  if (in == 0 || out == 0) return 0;
  std::int64_t most = 0;
  for (std::size_t i = 0; i < out; ++i) most = std::max(most, window(i, in, out, filter).xsize);
  return static_cast<std::size_t>(most);
}

bool resample_axis_plan(std::size_t in, std::size_t out, ResampleFilter filter,
                        std::size_t max_taps, std::int32_t* start, std::int32_t* count,
                        float* weights) {
  if (in == 0 || out == 0 || !start || !count || !weights) return false;
  if (max_taps < resample_max_taps(in, out, filter) || max_taps > 4096) return false;
  double w[4096];
  for (std::size_t i = 0; i < out; ++i) {
    std::int64_t xmin = 0;
    const std::int64_t n = weights_for(i, in, out, filter, w, &xmin);
    start[i] = static_cast<std::int32_t>(xmin);
    count[i] = static_cast<std::int32_t>(n);
    for (std::size_t j = 0; j < max_taps; ++j) {
      weights[i * max_taps + j] =
          static_cast<std::int64_t>(j) < n ? static_cast<float>(w[j]) : 0.0f;
    }
  }
  return true;
}

bool resample_aa_rows(const ResampleAxis& y, const ResampleAxis& x, std::size_t channels,
                      const float* src, float* tmp, float* dst, std::size_t row_begin,
                      std::size_t row_end) {
  if (!axis_ok(y) || !axis_ok(x) || channels == 0 || !src || !tmp || !dst || row_begin > row_end ||
      row_end > y.out) {
    return false;
  }
  if (row_begin == row_end) return true;
  const std::size_t C = channels;
  const std::size_t src_first = static_cast<std::size_t>(y.start[row_begin]);
  std::size_t src_last = src_first;  // exclusive
  for (std::size_t r = row_begin; r < row_end; ++r) {
    src_last = std::max(src_last, static_cast<std::size_t>(y.start[r] + y.count[r]));
  }
  // Horizontal pass: source rows [src_first, src_last) -> tmp (in_h × out_w × C).
  for (std::size_t sy = src_first; sy < src_last; ++sy) {
    const float* row = src + sy * x.in * C;
    float* t = tmp + sy * x.out * C;
    for (std::size_t ox = 0; ox < x.out; ++ox) {
      const float* w = x.weights + ox * x.max_taps;
      const float* p = row + static_cast<std::size_t>(x.start[ox]) * C;
      const std::int32_t n = x.count[ox];
      float* o = t + ox * C;
      for (std::size_t c = 0; c < C; ++c) o[c] = 0.0f;
      for (std::int32_t j = 0; j < n; ++j) {
        const float wj = w[j];
        const float* pj = p + static_cast<std::size_t>(j) * C;
        for (std::size_t c = 0; c < C; ++c) o[c] += wj * pj[c];
      }
    }
  }
  // Vertical pass over whole rows (out_w · C contiguous values).
  const std::size_t row_len = x.out * C;
  for (std::size_t oy = row_begin; oy < row_end; ++oy) {
    const float* w = y.weights + oy * y.max_taps;
    const float* p = tmp + static_cast<std::size_t>(y.start[oy]) * row_len;
    float* o = dst + oy * row_len;
    for (std::size_t k = 0; k < row_len; ++k) o[k] = 0.0f;
    for (std::int32_t j = 0; j < y.count[oy]; ++j) {
      const float wj = w[j];
      const float* pj = p + static_cast<std::size_t>(j) * row_len;
      for (std::size_t k = 0; k < row_len; ++k) o[k] += wj * pj[k];
    }
  }
  return true;
}

bool resample_aa_ref(ResampleFilter filter, std::size_t channels, std::size_t in_h,
                     std::size_t in_w, const float* src, std::size_t out_h, std::size_t out_w,
                     float* dst) {
  if (channels == 0 || in_h == 0 || in_w == 0 || out_h == 0 || out_w == 0 || !src || !dst) {
    return false;
  }
  if (resample_max_taps(in_h, out_h, filter) > 4096 ||
      resample_max_taps(in_w, out_w, filter) > 4096) {
    return false;
  }
  double wy[4096], wx[4096];
  for (std::size_t oy = 0; oy < out_h; ++oy) {
    std::int64_t y0 = 0;
    const std::int64_t ny = weights_for(oy, in_h, out_h, filter, wy, &y0);
    for (std::size_t ox = 0; ox < out_w; ++ox) {
      std::int64_t x0 = 0;
      const std::int64_t nx = weights_for(ox, in_w, out_w, filter, wx, &x0);
      for (std::size_t c = 0; c < channels; ++c) {
        double acc = 0.0;
        for (std::int64_t j = 0; j < ny; ++j) {
          double row = 0.0;
          for (std::int64_t i = 0; i < nx; ++i) {
            row +=
                wx[i] *
                src[(static_cast<std::size_t>(y0 + j) * in_w + static_cast<std::size_t>(x0 + i)) *
                        channels +
                    c];
          }
          acc += wy[j] * row;
        }
        dst[(oy * out_w + ox) * channels + c] = static_cast<float>(acc);
      }
    }
  }
  return true;
}

}  // namespace gendp::kernels
