// engine/region_geometry.h: "inside the outer box" is strict, and an enforced region that cannot
// take over the robots where they are says which robot and where (a live `set` is refused with
// it, through Simulation::SetControls).

#include "engine/region_geometry.h"

#include <gtest/gtest.h>

namespace guk {
namespace {

TEST(RegionGeometry, ARegionMustHoldTheRobotsStrictlyInsideItsOuterBox) {
  RegionConfig region;
  region.outer = {-1, 1, -1, 1};
  region.inner = {-0.5, 0.5, -0.5, 0.5};
  double q[] = {0, 0, 0, 0.9, 0, 0};  // two robots, (x, y, θ) each
  EXPECT_FALSE(RegionMisfit(region, q, 2));
  EXPECT_EQ(FirstRobotOutsideOuterBox(region.outer, q, 2), -1);
  q[3] = 1.0;  // on the boundary: outside
  const auto misfit = RegionMisfit(region, q, 2);
  ASSERT_TRUE(misfit);
  EXPECT_NE(misfit->find("robot 1"), std::string::npos) << *misfit;
  EXPECT_EQ(FirstRobotOutsideOuterBox(region.outer, q, 2), 1);
  EXPECT_FALSE(InsideOuterBox(region.outer, 1.0, 0.0));
  EXPECT_EQ(OuterBoxDistance(region.outer, 1.0, 0.0), 0.0);
  region.enforce = false;  // drawn only: nothing to hold
  EXPECT_FALSE(RegionMisfit(region, q, 2));
}

}  // namespace
}  // namespace guk
