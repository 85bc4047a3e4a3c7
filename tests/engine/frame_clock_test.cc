// Frame and control instants are the doubles nearest the decimals a user reads (12.3, not
// 12.300000000000001), checked against strtod of the decimal text written out digit by digit.

#include "engine/frame_clock.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <string>

#include <gtest/gtest.h>

namespace guk {
namespace {

// The decimal value ticks / 10^digits as text, parsed by strtod (correctly rounded).
double Decimal(long ticks, int digits) {
  long scale = 1;
  for (int k = 0; k < digits; ++k) scale *= 10;
  char text[64];
  std::snprintf(text, sizeof text, "%ld.%0*ld", ticks / scale, digits, ticks % scale);
  return std::strtod(text, nullptr);
}

TEST(FrameClockTest, TenthsAreTheDecimalsExactly) {
  const FrameClock clock(0.1, 0.01);
  EXPECT_EQ(clock.numerator(), 1);
  EXPECT_EQ(clock.denominator(), 10);
  EXPECT_EQ(clock.FrameTime(1216), 121.6);
  EXPECT_NE(1216 * 0.1, 121.6);  // what the product gave: 121.60000000000001
  long wrong_products = 0;
  for (long k = 0; k <= 1000000; ++k) {
    ASSERT_EQ(clock.FrameTime(k), Decimal(k, 1)) << k;
    if (static_cast<double>(k) * 0.1 != Decimal(k, 1)) ++wrong_products;
  }
  EXPECT_GT(wrong_products, 100000);  // the old way was off on a good share of them
}

TEST(FrameClockTest, ControlInstantsAreTheDecimalsExactly) {
  const FrameClock clock(0.1, 0.01);
  EXPECT_EQ(clock.ControlTime(1216, 0), 121.6);
  EXPECT_EQ(clock.ControlTime(1216, 3), 121.63);
  for (long k = 0; k < 20000; ++k) {
    for (long c = 0; c < 10; ++c) ASSERT_EQ(clock.ControlTime(k, c), Decimal(10 * k + c, 2));
  }
  const FrameClock fine(0.02, 0.005);  // m = 50, four control steps per frame
  EXPECT_EQ(fine.denominator(), 50);
  for (long k = 0; k < 20000; ++k) {
    ASSERT_EQ(fine.FrameTime(k), Decimal(2 * k, 2));
    for (long c = 0; c < 4; ++c) ASSERT_EQ(fine.ControlTime(k, c), Decimal(20 * k + 5 * c, 3));
  }
}

TEST(FrameClockTest, OtherRatiosOfSmallIntegers) {
  const FrameClock thirds(1.0 / 3.0, 1.0 / 3.0);
  EXPECT_EQ(thirds.numerator(), 1);
  EXPECT_EQ(thirds.denominator(), 3);
  EXPECT_EQ(thirds.FrameTime(3), 1.0);
  EXPECT_EQ(thirds.FrameTime(7), 7.0 / 3.0);
  const FrameClock three_tenths(0.3, 0.1);  // 3/10: 0.9, where 3 × 0.3 = 0.8999999999999999
  EXPECT_EQ(three_tenths.FrameTime(3), 0.9);
  EXPECT_EQ(three_tenths.ControlTime(3, 1), 1.0);
  const FrameClock whole(2.0, 0.5);
  EXPECT_EQ(whole.FrameTime(5), 10.0);
  EXPECT_EQ(whole.ControlTime(5, 3), 11.5);
}

TEST(FrameClockTest, AnIrrationalStepFallsBackToTheProduct) {
  const double dt_out = std::numbers::pi / 10;
  const FrameClock clock(dt_out, dt_out / 4);
  EXPECT_EQ(clock.denominator(), 0);
  EXPECT_EQ(clock.FrameTime(7), 7 * dt_out);
  EXPECT_EQ(clock.ControlTime(7, 2), 7 * dt_out + 2 * (dt_out / 4));
}

}  // namespace
}  // namespace guk
