#include "control/dsp/iso14839.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace ambd::control {
namespace {

TEST(Iso14839, SensitivityZoneBoundaries) {
  EXPECT_EQ(sensitivity_zone(4.7), IsoZone::kA);
  EXPECT_EQ(sensitivity_zone(9.49), IsoZone::kA);
  EXPECT_EQ(sensitivity_zone(9.5), IsoZone::kB);
  EXPECT_EQ(sensitivity_zone(12.0), IsoZone::kC);
  EXPECT_EQ(sensitivity_zone(14.0), IsoZone::kD);
  EXPECT_EQ(sensitivity_zone(std::nan("")), IsoZone::kD);
}

TEST(Iso14839, DisplacementZoneIsFractionOfClearance) {
  const double c = 250e-6;
  EXPECT_EQ(displacement_zone(0.29 * c, c), IsoZone::kA);
  EXPECT_EQ(displacement_zone(-0.35 * c, c), IsoZone::kB);
  EXPECT_EQ(displacement_zone(0.45 * c, c), IsoZone::kC);
  EXPECT_EQ(displacement_zone(0.5 * c, c), IsoZone::kD);
  EXPECT_EQ(to_string(IsoZone::kC), "C");
}

}  // namespace
}  // namespace ambd::control
