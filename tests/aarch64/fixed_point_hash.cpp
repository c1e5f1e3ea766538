// Runs every fixed-point kernel on fixed inputs and prints one FNV-1a hash per output.
// tests/aarch64/check.sh builds it natively and for aarch64 (run under qemu-user) and
// requires identical lines: the fixed-point paths are integer-only, so they must give the
// same bits on every platform.
#include <cstdint>
#include <cstdio>
#include <vector>

#include "kernels/backproject.h"
#include "kernels/ball_query.h"
#include "tests/aarch64/check_support.h"

namespace {
using namespace gendp;
using namespace gendp::kernels;

using check::Lcg;

using check::fnv1a;

template <class T>
void print(const char* name, const std::vector<T>& v) {
  std::printf("%-28s %016llx\n", name, static_cast<unsigned long long>(fnv1a(v)));
}

}  // namespace

int main() {
  Lcg rng{42};
  // Back-projection of 4 views, 240×320, parameters built from exact binary fractions.
  const int w = 320, h = 240;
  std::vector<std::int32_t> all_x, all_y, all_z, tables;
  std::vector<std::uint8_t> all_valid;
  for (int view = 0; view < 4; ++view) {
    BackprojectParams p;
    p.width = w;
    p.height = h;
    p.intrinsics = {300.0f + view, 301.5f - view, 159.25f, 119.75f};
    // A rotation about z by a Pythagorean angle (3/5, 4/5): exact in float.
    const float c = (view % 2) ? 0.6f : 0.8f, s = (view % 2) ? 0.8f : 0.6f;
    const float r[9] = {c, 0, s, s * s, c, -s * c, -s * c, s, c * c};
    for (int i = 0; i < 9; ++i) p.cam_to_world.r[i] = r[i];
    p.cam_to_world.t[0] = 0.125f * view;
    p.cam_to_world.t[1] = -0.25f;
    p.cam_to_world.t[2] = 0.5f;
    p.workspace = Box3{{-0.75f, -0.5f, 0.0f}, {0.75f, 1.0f, 1.5f}};
    std::vector<std::uint16_t> depth(w * h);
    for (auto& d : depth)
      d = static_cast<std::uint16_t>(rng.next() % 8 ? 200 + rng.next() % 1800 : 0);
    std::vector<std::int32_t> ax(3 * w), ay(3 * h), x(w * h), y(w * h), z(w * h);
    std::vector<std::uint8_t> valid(w * h);
    const BackprojectFixedParams f = prepare_backproject_fixed(p, ax.data(), ay.data());
    backproject_fixed(f, depth.data(), x.data(), y.data(), z.data(), valid.data());
    tables.insert(tables.end(), ax.begin(), ax.end());
    tables.insert(tables.end(), ay.begin(), ay.end());
    tables.insert(tables.end(), f.t, f.t + 3);
    all_x.insert(all_x.end(), x.begin(), x.end());
    all_y.insert(all_y.end(), y.begin(), y.end());
    all_z.insert(all_z.end(), z.begin(), z.end());
    all_valid.insert(all_valid.end(), valid.begin(), valid.end());
  }
  print("backproject_fixed.tables", tables);
  print("backproject_fixed.x", all_x);
  print("backproject_fixed.y", all_y);
  print("backproject_fixed.z", all_z);
  print("backproject_fixed.valid", all_valid);

  // Ball query, 512 centroids × 32 over 4000 points in a 0.6 m cube, both paddings.
  const int n = 4000, m = 512;
  std::vector<std::int32_t> px(n), py(n), pz(n), cx(m), cy(m), cz(m);
  for (int i = 0; i < n; ++i) {
    px[i] = to_ball_query_units(static_cast<float>(rng.next() % 9600) / 16000.0f - 0.3f);
    py[i] = static_cast<std::int32_t>(rng.next() % 9600) - 4800;
    pz[i] = static_cast<std::int32_t>(rng.next() % 9600) - 4800;
  }
  for (int i = 0; i < m; ++i) {
    cx[i] = px[i * 7];
    cy[i] = py[i * 7];
    cz[i] = pz[i * 7];
  }
  const FixedPointsView pts{px.data(), py.data(), pz.data(), n};
  const FixedPointsView cen{cx.data(), cy.data(), cz.data(), m};
  print("ball_query.quantised_x", px);
  for (auto padding : {BallQueryPadding::kRepeatFirst, BallQueryPadding::kMinusOne}) {
    std::vector<std::int32_t> idx(m * 32), count(m), idx_ref(m * 32), count_ref(m);
    const BallQueryFixedParams q{640, 32, padding};
    ball_query_fixed(q, pts, cen, idx.data(), count.data());
    ball_query_fixed_ref(q, pts, cen, idx_ref.data(), count_ref.data());
    if (idx != idx_ref || count != count_ref) {
      std::printf("ball_query_fixed differs from its reference\n");
      return 1;
    }
    const bool minus_one = padding == BallQueryPadding::kMinusOne;
    print(minus_one ? "ball_query_fixed.idx.minus1" : "ball_query_fixed.idx.repeat", idx);
    print(minus_one ? "ball_query_fixed.count.minus1" : "ball_query_fixed.count.repeat", count);
  }
  return 0;
}
