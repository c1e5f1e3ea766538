#include "core/normalizer.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/init_error.h"

namespace gendp {
namespace {

TEST(MinMaxNormalizer, MapsLimitsToMinusOneAndOneAndBack) {
  const std::vector<float> lo{-2.0f, 0.0f, 10.0f}, hi{2.0f, 0.5f, 30.0f};
  MinMaxNormalizer n(lo, hi);
  const std::vector<float> x{-2.0f, 0.0f, 10.0f, 2.0f, 0.5f, 30.0f, 0.0f, 0.25f, 20.0f};
  std::vector<float> y(x.size()), back(x.size());
  ASSERT_TRUE(n.normalize(x, y));
  const std::vector<float> want{-1, -1, -1, 1, 1, 1, 0, 0, 0};
  for (std::size_t i = 0; i < y.size(); ++i) EXPECT_NEAR(y[i], want[i], 1e-6f) << i;
  ASSERT_TRUE(n.unnormalize(y, back));
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(back[i], x[i], 2e-6f * 30) << i;
}

TEST(MinMaxNormalizer, ConstantDimensionIsOnlyCentred) {
  // Diffusion Policy: range < 1e-4 keeps scale 1 and moves min to 0.
  const std::vector<float> lo{3.0f}, hi{3.00001f};
  MinMaxNormalizer n(lo, hi);
  EXPECT_EQ(n.scale()[0], 1.0f);
  EXPECT_EQ(n.offset()[0], -3.0f);
  std::vector<float> x{3.5f}, y(1);
  ASSERT_TRUE(n.normalize(x, y));
  EXPECT_FLOAT_EQ(y[0], 0.5f);
}

TEST(MinMaxNormalizer, InPlaceAndSizeChecks) {
  const std::vector<float> lo{0.0f, 0.0f}, hi{1.0f, 2.0f};
  MinMaxNormalizer n(lo, hi);
  std::vector<float> x{0.5f, 1.0f};
  ASSERT_TRUE(n.normalize(x, x));
  EXPECT_FLOAT_EQ(x[0], 0.0f);
  EXPECT_FLOAT_EQ(x[1], 0.0f);
  std::vector<float> odd(3), out(3);
  EXPECT_FALSE(n.normalize(odd, out));
  std::vector<float> out2(2);
  EXPECT_FALSE(n.unnormalize(odd, out2));
}

TEST(MinMaxNormalizer, BadStatisticsNameTheDimension) {
  const std::vector<float> lo{0.0f, 1.0f}, hi{1.0f, 0.0f};
  try {
    MinMaxNormalizer n(lo, hi, "actions");
    FAIL() << "min > max accepted";
  } catch (const InitError& e) {
    EXPECT_NE(std::string(e.what()).find("actions: dimension 1"), std::string::npos) << e.what();
  }
  const std::vector<float> one{0.0f};
  EXPECT_THROW(MinMaxNormalizer(one, lo), InitError);
  const std::vector<float> nan{std::numeric_limits<float>::quiet_NaN()};
  EXPECT_THROW(MinMaxNormalizer(nan, one), InitError);
}

}  // namespace
}  // namespace gendp
