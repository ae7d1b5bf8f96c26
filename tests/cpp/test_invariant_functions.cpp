// The invariants unit (seaic/safety/invariants.hpp) on hand-worked samples: each regime, each policy, the edges.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "seaic/safety/invariants.hpp"

namespace inv = seaic::invariants;

TEST(InvariantFunctions, ExceedsIsRelativeAndCountsNaNAsAbove) {
  EXPECT_FALSE(inv::exceeds(1.0 + 0.5e-9, 1.0, 1e-9));
  EXPECT_TRUE(inv::exceeds(1.0 + 2e-9, 1.0, 1e-9));
  EXPECT_FALSE(inv::exceeds(2.0 * (1.0 + 0.5e-9), 2.0, 1e-9));  // relative to the limit
  EXPECT_TRUE(inv::exceeds(std::numeric_limits<double>::quiet_NaN(), 1.0, 1e-9));
}

TEST(InvariantFunctions, BelowTheLimitTheTotalEnergyIsHeldAboveItThePower) {
  // T + V_b = 0.6 J < 1 J: E_tot is judged, the power not at all.
  inv::EnergyVerdict v = inv::check_energy(0.4, 0.2, 1.0 + 0.5e-9, 50.0, 1.0);
  EXPECT_TRUE(v.below_limit);
  EXPECT_TRUE(v.ok);
  EXPECT_NEAR(v.energy_excess, 0.5e-9, 1e-15);
  EXPECT_EQ(v.injected_power, -std::numeric_limits<double>::infinity());
  EXPECT_FALSE(inv::check_energy(0.4, 0.2, 1.01, 0.0, 1.0).ok);
  // T + V_b = 1 J: at the limit the spring can make no more room; no power may go in, however small E_tot.
  v = inv::check_energy(0.8, 0.2, 5.0, -3.0, 1.0);
  EXPECT_FALSE(v.below_limit);
  EXPECT_TRUE(v.ok);
  EXPECT_EQ(v.injected_power, -3.0);
  EXPECT_FALSE(inv::check_energy(0.8, 0.2, 1.0, 2e-9, 1.0).ok);
  EXPECT_TRUE(inv::check_energy(0.8, 0.2, 1.0, 0.5e-9, 1.0).ok);
}

TEST(InvariantFunctions, PowerIsJudgedAgainstPMaxRelatively) {
  const inv::PowerVerdict v = inv::check_power(3.0, 2.0);
  EXPECT_DOUBLE_EQ(v.power_excess, 0.5);
  EXPECT_FALSE(v.ok);
  EXPECT_TRUE(inv::check_power(2.0 * (1 + 0.5e-9), 2.0).ok);
  EXPECT_TRUE(inv::check_power(-100.0, 2.0).ok);
}

TEST(InvariantFunctions, TheBalanceCountsEveryFlowWithItsSign) {
  // 12 J at the start, 3 J delivered, 0.5 J discarded by a cap, 0.25 J of deficit, 1 J refilled: 9.75 J stored.
  EXPECT_DOUBLE_EQ(inv::tank_balance_error(9.75, 12.0, 3.0, 0.5, 0.25, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(inv::tank_balance_error(9.5, 12.0, 3.0, 0.5, 0.25, 1.0), 0.25);
  EXPECT_DOUBLE_EQ(inv::tank_balance_error(10.0, 12.0, 3.0, 0.5, 0.25, 1.0), 0.25);
}

TEST(InvariantFunctions, TheLedgerComparisonFollowsThePolicy) {
  const Eigen::Vector2d tanks(5.0, 7.0), ledger(4.5, 7.0), refilled(0.5, 0.0);
  // per_joint and shared: entry by entry, the refills not counted.
  EXPECT_DOUBLE_EQ(inv::tank_ledger_error(seaic::TankPolicy::per_joint, false, tanks, ledger, refilled, 0, 0, 0, 0),
                   0.5);
  EXPECT_DOUBLE_EQ(inv::tank_ledger_error(seaic::TankPolicy::shared, true, tanks, ledger, refilled, 0, 0, 0, 0), 0.5);
  // budgeted without a cap: the ledger plus the refills.
  EXPECT_DOUBLE_EQ(inv::tank_ledger_error(seaic::TankPolicy::budgeted, false, tanks, ledger, refilled, 0, 0, 0, 0),
                   0.0);
  // budgeted with a cap: the totals, 12 J stored of 13 J initial less 2 J delivered, 0.5 J discarded, 0.5 J refilled.
  EXPECT_DOUBLE_EQ(
      inv::tank_ledger_error(seaic::TankPolicy::budgeted, true, tanks, ledger, refilled, 12.0, 13.0, 2.0, 0.5), 1.0);
  EXPECT_TRUE(std::isnan(inv::tank_ledger_error(seaic::TankPolicy::per_joint, false, tanks, Eigen::Vector3d::Zero(),
                                                refilled, 0, 0, 0, 0)));
}

TEST(InvariantFunctions, ANaNEnergyOrPowerIsNotOk) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(inv::check_energy(nan, 0.0, 0.5, 0.0, 1.0).ok);
  EXPECT_FALSE(inv::check_energy(0.4, 0.0, nan, 0.0, 1.0).ok);
  EXPECT_FALSE(inv::check_energy(1.5, 0.0, 2.0, nan, 1.0).ok);
  EXPECT_FALSE(inv::check_power(nan, 2.0).ok);
}
