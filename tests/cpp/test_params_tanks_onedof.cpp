// Parameter validation, the energy tanks on their own, and the 1-DOF controller by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "seaic/control/controller_params.hpp"
#include "seaic/control/energy_tanks.hpp"
#include "seaic/control/one_dof_controller.hpp"
#include "seaic/errors.hpp"

using seaic::ControllerParams;
using seaic::InvalidParameter;

namespace {
void expect_rejected(const std::function<void(ControllerParams&)>& spoil, const std::string& field) {
  ControllerParams p = ControllerParams::paper(7);
  spoil(p);
  try {
    p.validate(7);
    ADD_FAILURE() << "accepted a bad " << field;
  } catch (const InvalidParameter& e) {
    EXPECT_EQ(e.parameter(), field) << e.what();
  }
}
}  // namespace

TEST(ControllerParams, PaperDefaultsAreValid) {
  EXPECT_NO_THROW(ControllerParams::paper(7).validate(7));
}

TEST(ControllerParams, EveryBadFieldIsRejectedByName) {
  expect_rejected([](auto& p) { p.K_t(0, 0) = -1; }, "K_t");
  expect_rejected([](auto& p) { p.K_t(0, 1) = 5; }, "K_t");  // not symmetric
  expect_rejected([](auto& p) { p.K_t(2, 2) = NAN; }, "K_t");
  expect_rejected([](auto& p) { p.K_o = Eigen::Matrix3d::Zero(); }, "K_o");
  expect_rejected([](auto& p) { p.K_o(1, 0) = 3; }, "K_o");
  expect_rejected([](auto& p) { p.K_o = Eigen::Vector3d(10, 10, 100).asDiagonal(); }, "K_o");  // G_o not PSD
  expect_rejected([](auto& p) { p.K_o(0, 0) = INFINITY; }, "K_o");
  expect_rejected([](auto& p) { p.K_c(0, 1) = 1; }, "K_c");                            // not symmetric
  expect_rejected([](auto& p) { p.K_c = 400 * Eigen::Matrix3d::Identity(); }, "K_c");  // K not PD
  expect_rejected([](auto& p) { p.K_c(2, 2) = NAN; }, "K_c");
  expect_rejected([](auto& p) { p.B = Eigen::MatrixXd::Identity(6, 6); }, "B");
  expect_rejected([](auto& p) { p.B = Eigen::MatrixXd(); }, "B");
  expect_rejected([](auto& p) { p.B(3, 3) = 0; }, "B");
  expect_rejected([](auto& p) { p.B(3, 4) = 1; }, "B");
  expect_rejected([](auto& p) { p.B(0, 0) = NAN; }, "B");
  for (double bad : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    expect_rejected([bad](auto& p) { p.E_max = bad; }, "E_max");
    expect_rejected([bad](auto& p) { p.P_max = bad; }, "P_max");
    expect_rejected([bad](auto& p) { p.tank_epsilon = bad; }, "tank_epsilon");
    expect_rejected([bad](auto& p) { p.period = bad; }, "period");
  }
  expect_rejected([](auto& p) { p.tank_epsilon = 12.0; }, "tank_epsilon");  // must be below the initial energy
  expect_rejected([](auto& p) { p.tank_initial_energy = Eigen::VectorXd::Constant(3, 12); }, "tank_initial_energy");
  expect_rejected([](auto& p) { p.tank_initial_energy = Eigen::VectorXd::Constant(7, NAN); }, "tank_initial_energy");
  expect_rejected([](auto& p) { p.tank_initial_energy = Eigen::VectorXd::LinSpaced(7, 0.1, 12); }, "tank_epsilon");
  expect_rejected([](auto& p) { p.tank_max_energy = 10.0; }, "tank_max_energy");
  expect_rejected([](auto& p) { p.tank_max_energy = NAN; }, "tank_max_energy");
  for (double bad : {-1.0, std::nan(""), HUGE_VAL}) {
    expect_rejected([bad](auto& p) { p.tank_budget = bad; }, "tank_budget");
    expect_rejected([bad](auto& p) { p.tank_refill_power = bad; }, "tank_refill_power");
    expect_rejected([bad](auto& p) { p.task_energy_window = bad; }, "task_energy_window");
  }
  expect_rejected([](auto& p) { p.task_energy_window = 0.0; }, "task_energy_window");
  expect_rejected([](auto& p) { p.tank_policy = static_cast<seaic::TankPolicy>(7); }, "tank_policy");
  auto budgeted = [](double power) {
    return [power](ControllerParams& p) {
      p.tank_policy = seaic::TankPolicy::budgeted;
      p.tank_refill_power = power;
    };
  };
  expect_rejected(budgeted(0.0), "tank_refill_power");  // a budget that can never be drawn
  expect_rejected(budgeted(2.5), "tank_refill_power");  // above P_max = 2 W
  ControllerParams ok = ControllerParams::paper(7);
  budgeted(2.0)(ok);
  EXPECT_NO_THROW(ok.validate(7));
}

// The shared reservoir: one charge for the arm's port energy, one fade and one guard factor for every joint;
// a policy change keeps the energy.
TEST(EnergyTanks, SharedReservoirPaysForTheWholeArm) {
  seaic::EnergyTanks tanks(3);
  const Eigen::Vector3d H0(1.0, 2.0, 3.0);
  tanks.reset(H0, seaic::TankPolicy::shared);
  EXPECT_DOUBLE_EQ(tanks.total_energy(), 6.0);
  EXPECT_EQ(tanks.energy(), Eigen::Vector3d::Constant(6.0));
  // Joint 1 draws 4 J (more than its own 1 J), joint 2 returns 1 J: the reservoir pays 3 J, no deficit.
  tanks.absorb(Eigen::Vector3d(4.0, -1.0, 0.0), Eigen::Vector3d(1.0, 1.0, 0.0), INFINITY);
  EXPECT_DOUBLE_EQ(tanks.total_energy(), 3.0);
  EXPECT_EQ(tanks.total_deficit(), 0.0);
  // An upper bound of 2 J per tank is 6 J for the reservoir: 4 J returned leaves 6 J and discards 1 J.
  tanks.absorb(Eigen::Vector3d(-4.0, 0.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(tanks.total_energy(), 6.0);
  EXPECT_DOUBLE_EQ(tanks.discarded()(0), 1.0);
  EXPECT_DOUBLE_EQ(tanks.discarded().sum(), 1.0);
  // Below ε every joint fades by the reservoir's H/ε, the same factor.
  tanks.reset(Eigen::Vector3d::Constant(0.1), seaic::TankPolicy::shared);  // 0.3 J, ε = 0.6 J: H/ε = 0.5
  Eigen::Vector3d out;
  seaic::VectorXb depleted(3);
  const Eigen::Vector3d tau(1.0, -2.0, 3.0), still = Eigen::Vector3d::Zero(), heavy = Eigen::Vector3d::Constant(1e9);
  EXPECT_FALSE(tanks.gate(tau, still, heavy, 0.6, 1e-3, seaic::DepletedLaw::fade, out, depleted));
  EXPECT_TRUE(out.isApprox(0.5 * tau, 1e-15));
  EXPECT_TRUE(depleted.all());
  // The guard: one factor s for the arm's foreseen draw Σ (s a_n + s² b_n) = ½ H.
  tanks.reset(Eigen::Vector3d::Constant(1.0), seaic::TankPolicy::shared);
  const Eigen::Vector3d qd(1000.0, 0.0, 1000.0);
  EXPECT_TRUE(tanks.gate(tau, qd, heavy, 0.5, 1e-3, seaic::DepletedLaw::fade, out, depleted));
  const double s = out(0) / tau(0), h = seaic::tank_guard_horizon * 1e-3;
  EXPECT_TRUE(out.isApprox(s * tau, 1e-15));
  EXPECT_NEAR(s * tau.dot(qd) * h, seaic::tank_guard_fraction * 3.0, 1e-6);  // b ≈ 0 on a heavy arm
  // Policy changes keep the total: the reservoir split in proportion to the initial energies, and back.
  tanks.reset(H0, seaic::TankPolicy::shared);
  tanks.absorb(Eigen::Vector3d(3.0, 0.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0), INFINITY);  // 3 J left
  tanks.set_policy(seaic::TankPolicy::per_joint, H0);
  EXPECT_TRUE(tanks.energy().isApprox(Eigen::Vector3d(0.5, 1.0, 1.5), 1e-15));
  tanks.set_policy(seaic::TankPolicy::shared, H0);
  EXPECT_DOUBLE_EQ(tanks.total_energy(), 3.0);
}

// Refill: toward the target, at most the amount given, in proportion to each tank's shortfall; the balance
// H = H(0) − Σ τ·Δq − discarded + deficit + refilled exact.
TEST(EnergyTanks, RefillIsProportionalBoundedAndBooked) {
  seaic::EnergyTanks tanks(3);
  const Eigen::Vector3d H0 = Eigen::Vector3d::Constant(2.0);
  tanks.reset(H0, seaic::TankPolicy::budgeted);
  tanks.absorb(Eigen::Vector3d(1.0, 0.5, -1.0), Eigen::Vector3d::Ones(), INFINITY);  // 1, 1.5, 3 J
  EXPECT_DOUBLE_EQ(tanks.refill(H0, 0.3), 0.3);  // shortfalls 1 and 0.5: 0.2 and 0.1
  EXPECT_TRUE(tanks.energy().isApprox(Eigen::Vector3d(1.2, 1.6, 3.0), 1e-15));
  EXPECT_DOUBLE_EQ(tanks.refill(H0, 10.0), 1.2);  // the rest of the shortfall, never above the target
  EXPECT_TRUE(tanks.energy().isApprox(Eigen::Vector3d(2.0, 2.0, 3.0), 1e-15));
  EXPECT_EQ(tanks.refill(H0, 10.0), 0.0);
  EXPECT_TRUE(tanks.refilled().isApprox(Eigen::Vector3d(1.0, 0.5, 0.0), 1e-15));
  const Eigen::Vector3d ledger = H0 - Eigen::Vector3d(1.0, 0.5, -1.0) + tanks.refilled();
  EXPECT_LT((tanks.energy() - ledger).cwiseAbs().maxCoeff(), 1e-15);
  tanks.reset(H0, seaic::TankPolicy::shared);
  EXPECT_EQ(tanks.refill(H0, 1.0), 0.0);  // the reservoir is not refilled
}

// The task's energy rate: a constant draw gives its rate; a joint that returns energy counts as 0 per joint
// and nets out pooled; the window forgets what is older than it.
TEST(TaskEnergyRate, SlidingWindowAgainstClosedForms) {
  seaic::TaskEnergyRate rate(2);
  EXPECT_EQ(rate.rate(false), 0.0);
  const double dt = 1e-3, window = 1.0;
  for (int k = 0; k < 3000; ++k) rate.add(Eigen::Vector2d(2.0 * dt, -0.5 * dt), dt, window);  // 2 W and −0.5 W
  EXPECT_NEAR(rate.rate(false), 2.0, 1e-9);
  EXPECT_NEAR(rate.rate(true), 1.5, 1e-9);
  for (int k = 0; k < 1000; ++k) rate.add(Eigen::Vector2d(0.0, 0.0), dt, window);  // a full window of rest
  EXPECT_LT(rate.rate(false), 2.0 / seaic::TaskEnergyRate::buckets + 1e-9);        // at most one old bucket left
  for (int k = 0; k < 2000; ++k) rate.add(Eigen::Vector2d(0.0, 0.0), dt, window);
  EXPECT_EQ(rate.rate(false), 0.0);
  rate.reset();
  rate.add(Eigen::Vector2d(3e-3, 0.0), dt, window);  // one period: its own rate
  EXPECT_NEAR(rate.rate(false), 3.0, 1e-12);
}

TEST(EnergyTanks, TheBudgetPaysAtMostItselfAndIsClearedByReset) {
  // Two tanks 1 J and 1.5 J below their 3 J targets; a 1 J budget paid out at most 0.4 J per call: 0.4, 0.4, then
  // the 0.2 J left, then nothing. reset() gives the budget back.
  seaic::EnergyTanks tanks(2);
  const Eigen::Vector2d target(3.0, 3.0);
  tanks.reset(Eigen::Vector2d(2.0, 1.5), seaic::TankPolicy::budgeted);
  EXPECT_NEAR(tanks.refill_from_budget(target, 1.0, 0.4), 0.4, 1e-15);
  EXPECT_NEAR(tanks.refill_from_budget(target, 1.0, 0.4), 0.4, 1e-15);
  EXPECT_NEAR(tanks.refill_from_budget(target, 1.0, 0.4), 0.2, 1e-15);
  EXPECT_EQ(tanks.refill_from_budget(target, 1.0, 0.4), 0.0);
  EXPECT_NEAR(tanks.budget_spent(), 1.0, 1e-15);
  EXPECT_NEAR(tanks.refilled().sum(), 1.0, 1e-15);
  EXPECT_NEAR(tanks.total_energy(), 4.5, 1e-15);
  tanks.reset(Eigen::Vector2d(2.0, 1.5), seaic::TankPolicy::budgeted);
  EXPECT_EQ(tanks.budget_spent(), 0.0);
  EXPECT_NEAR(tanks.refill_from_budget(target, 1.0, 0.4), 0.4, 1e-15);
}

TEST(EnergyTanks, GuardForeseesTheHeldTorquesOwnMotion) {
  // A joint at rest on a light link (1e-4 kg·m²): a held 10 N·m moves it by ½ τ Δt²/m and draws ½ τ² Δt²/m =
  // 0.5 J in one period, five times what the tank holds. The guard foresees that draw (over two periods) and
  // leaves a torque whose realized draw, even over a period twice the nominal one, is within half the tank.
  const double m = 1e-4, dt = 1e-3, H = 0.1;
  for (double qd : {0.0, 0.5, -0.5}) {
    const seaic::TankGate g = seaic::gate_tank(H, 10.0, qd, m, 0.01, dt, seaic::DepletedLaw::fade);
    EXPECT_TRUE(g.guarded);
    for (double period : {dt, 2 * dt}) {
      const double dq = qd * period + 0.5 * g.torque / m * period * period;  // the realized increment
      EXPECT_LE(g.torque * dq, seaic::tank_guard_fraction * H * (1 + 1e-12)) << qd << " " << period;
    }
    const double h = seaic::tank_guard_horizon * dt;
    EXPECT_NEAR(g.torque * (qd * h + 0.5 * g.torque / m * h * h), seaic::tank_guard_fraction * H, 1e-12);
  }
  // On a heavy link the forecast is the paper's τ·q̇·Δt, and a small draw passes unchanged.
  EXPECT_FALSE(seaic::gate_tank(12.0, 10.0, 0.5, 2.0, 0.5, dt, seaic::DepletedLaw::fade).guarded);
}

TEST(EnergyTanks, OutputIsContinuousAcrossEpsilon) {
  seaic::EnergyTanks tanks(1);
  const double eps = 0.5;
  Eigen::VectorXd tau(1), qd(1), out_above(1), out_below(1), heavy = Eigen::VectorXd::Constant(1, 1e3);
  Eigen::Array<bool, Eigen::Dynamic, 1> dep(1);
  tau << 7.0;
  qd << 0.1;
  for (double delta : {1e-3, 1e-6, 1e-9}) {
    tanks.reset(Eigen::VectorXd::Constant(1, eps * (1 + delta)));
    tanks.gate(tau, qd, heavy, eps, 1e-3, seaic::DepletedLaw::fade, out_above, dep);
    EXPECT_FALSE(dep(0));
    tanks.reset(Eigen::VectorXd::Constant(1, eps * (1 - delta)));
    tanks.gate(tau, qd, heavy, eps, 1e-3, seaic::DepletedLaw::fade, out_below, dep);
    EXPECT_TRUE(dep(0));
    EXPECT_NEAR(out_above(0), out_below(0), 2 * 7.0 * delta);
  }
  // Depleted: τ_o = τ_c H/ε (28)-(29); empty: no torque.
  tanks.reset(Eigen::VectorXd::Constant(1, 0.25));
  tanks.gate(tau, qd, heavy, eps, 1e-3, seaic::DepletedLaw::fade, out_below, dep);
  EXPECT_DOUBLE_EQ(out_below(0), 3.5);
  tanks.reset(Eigen::VectorXd::Constant(1, 0.0));
  tanks.gate(tau, qd, heavy, eps, 1e-3, seaic::DepletedLaw::fade, out_below, dep);
  EXPECT_EQ(out_below(0), 0.0);
}

TEST(EnergyTanks, ExactChargeUpperBoundAndGuard) {
  seaic::EnergyTanks tanks(2);
  tanks.reset(Eigen::Vector2d(12.0, 1.0));
  tanks.absorb(Eigen::Vector2d(10.0, -4.0), Eigen::Vector2d(0.002, 0.5), 12.5);
  EXPECT_DOUBLE_EQ(tanks.energy()(0), 12.0 - 0.02);
  EXPECT_DOUBLE_EQ(tanks.energy()(1), 3.0);  // −(−4 N·m)(0.5 rad): 2 J flowed back into the tank
  EXPECT_EQ(tanks.discarded().sum(), 0.0);
  tanks.absorb(Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(0.0, 0.0), 2.5);  // an upper bound of 2.5 J
  EXPECT_DOUBLE_EQ(tanks.energy()(0), 2.5);
  EXPECT_DOUBLE_EQ(tanks.energy()(1), 2.5);
  EXPECT_DOUBLE_EQ(tanks.discarded()(0), 11.98 - 2.5);
  EXPECT_DOUBLE_EQ(tanks.discarded()(1), 0.5);
  // Overdrawn (a period much longer than foreseen): set to 0, the shortfall recorded.
  tanks.absorb(Eigen::Vector2d(10.0, 0.0), Eigen::Vector2d(0.3, 0.0), 2.5);
  EXPECT_EQ(tanks.energy()(0), 0.0);
  EXPECT_DOUBLE_EQ(tanks.deficit()(0), 0.5);
  // Guard: on heavy links the draw foreseen over two periods, τ q̇ 2Δt, may take at most half of a tank.
  Eigen::Vector2d out;
  Eigen::Array<bool, Eigen::Dynamic, 1> dep(2);
  tanks.reset(Eigen::Vector2d(1.0, 1.0));
  const bool guarded = tanks.gate(Eigen::Vector2d(100.0, 1.0), Eigen::Vector2d(10.0, 1.0),
                                  Eigen::Vector2d::Constant(INFINITY), 0.5, 1e-3, seaic::DepletedLaw::fade, out, dep);
  EXPECT_TRUE(guarded);
  EXPECT_NEAR(out(0) * 10.0 * 2e-3, 0.5, 1e-12);
  EXPECT_EQ(out(1), 1.0);
}

TEST(OneDofController, HandComputedCases) {
  seaic::OneDofParams p;
  p.mass = 2.0;
  p.stiffness = 100.0;
  p.damping = 10.0;
  p.E_max = 1.0;
  p.P_max = 2.0;
  p.tank = false;
  seaic::OneDofController c(p);
  struct Case {
    double x_d, x, xd, k, b, F;
    bool energy, power;
  };
  const Case cases[] = {
      {0.1, 0.0, 0.0, 100.0, 10.0, 10.0, false, false},  // E = 0.5 J ≤ 1: k0; P = 0: b0
      {0.2, 0.0, 0.5, 37.5, 10.0, 2.5, true, false},     // E = 2.25 J: k = (2 − 0.5)/0.04; P = 1.25 W
      {0.1, 0.0, 0.5, 100.0, 12.0, 4.0, false, true},    // E = 0.75 J; P(b0) = 2.5 W: b = (5 − 2)/0.25
      {0.1, 0.0, 1.5, 0.0, 10.0, -15.0, true, false},    // T = 2.25 J > E_max alone: k = 0
  };
  for (const Case& k : cases) {
    c.set_reference(k.x_d);
    c.reset(k.x);
    const double F = c.step(k.x, k.xd);
    const auto& t = c.telemetry();
    EXPECT_NEAR(t.stiffness, k.k, 1e-12);
    EXPECT_NEAR(t.damping, k.b, 1e-12);
    EXPECT_NEAR(F, k.F, 1e-12);
    EXPECT_EQ(t.energy_limit_active, k.energy);
    EXPECT_EQ(t.power_limit_active, k.power);
    if (k.power) EXPECT_NEAR(t.controller_power, p.P_max, 1e-12);
    if (k.energy && 0.5 * p.mass * k.xd * k.xd < p.E_max) EXPECT_NEAR(t.total_energy, p.E_max, 1e-12);
  }
}

TEST(OneDofController, TankPaysExactlyAndDecouplesWhenEmpty) {
  seaic::OneDofParams p;
  p.mass = 2.0;
  p.stiffness = 100.0;
  p.damping = 10.0;
  p.tank_initial_energy = 12.0;
  p.energy_limit = p.power_limit = false;
  seaic::OneDofController c(p);
  c.set_reference(0.1);
  c.reset(0.0);
  EXPECT_NEAR(c.step(0.0, 0.0), 10.0, 1e-12);  // F = k0 x_e
  c.step(0.001, 0.0);                          // the 10 N held over +1 mm cost 0.01 J
  EXPECT_NEAR(c.telemetry().tank_energy, 12.0 - 10.0 * 0.001, 1e-15);
  // An almost empty tank (law 26): the controller drives the mass towards x_d = 1 at 0.1 m/s and pays
  // ≈ 10 W; once H ≤ ε it is decoupled (F = 0) while F_c ẋ > 0, and passes F_c when ẋ reverses.
  p.tank_initial_energy = 0.6;
  p.tank_epsilon = 0.5;
  c.set_params(p);
  c.set_reference(1.0);
  c.reset(0.0);
  double x = 0.0;
  for (int i = 0; i < 50; ++i) {
    c.step(x, 0.1);
    x += 0.1 * 1e-3;
  }
  EXPECT_TRUE(c.telemetry().tank_depleted);
  EXPECT_GE(c.telemetry().tank_energy, 0.0);
  EXPECT_GT(c.telemetry().force_before_tank, 0.0);
  EXPECT_EQ(c.telemetry().force, 0.0);
  c.step(x, -0.1);  // moving against the force: F ẋ < 0, the power flows back
  EXPECT_NEAR(c.telemetry().force, c.telemetry().force_before_tank, 1e-12);
  EXPECT_GT(c.telemetry().force, 0.0);
  c.step(std::nan(""), 0.0);
  EXPECT_TRUE(c.telemetry().fault);
  EXPECT_EQ(c.telemetry().force, 0.0);
}

// The guard's noise margin: the bill is τ·Δq on measured positions, and Δq may carry up to 2δ of noise. With δ
// the guard keeps |τ_o|·2δ + τ_o q̇ h + ½ τ_o² h²/m within tank_guard_fraction·H (so any noise within δ leaves the
// tank above zero); without it, a still joint (q̇ = 0) passes the faded torque, which noise can then bill beyond H.
TEST(EnergyTanks, TheGuardsNoiseMarginKeepsAnEmptyTankFromBeingOverdrawnByNoise) {
  const double H = 1e-6, eps = 0.1, period = 1e-3, delta = 1e-3, m = 0.5;
  for (const double tau : {50.0, -50.0}) {
    const seaic::TankGate free = seaic::gate_tank(H, tau, 0.0, m, eps, period, seaic::DepletedLaw::fade);
    const double faded = tau * H / eps;
    EXPECT_NEAR(free.torque, faded, 1e-15);                                        // b alone does not bind here
    EXPECT_GT(std::abs(free.torque) * 2 * delta, seaic::tank_guard_fraction * H);  // noise can overdraw it
    const seaic::TankGate g = seaic::gate_tank(H, tau, 0.0, m, eps, period, seaic::DepletedLaw::fade, delta);
    EXPECT_TRUE(g.guarded);
    const double h = seaic::tank_guard_horizon * period;
    const double draw = std::abs(g.torque) * 2 * delta + 0.5 * g.torque * g.torque * h * h / m;
    EXPECT_NEAR(draw, seaic::tank_guard_fraction * H, 1e-12 * H);  // the largest torque the margin allows
    // The worst noise within δ bills at most 2δ|τ_o|: the tank keeps at least half of what it held.
    const seaic::TankCharge c = seaic::charge_tank(H, g.torque, std::copysign(2 * delta, g.torque), INFINITY);
    EXPECT_EQ(c.deficit, 0.0);
    EXPECT_GE(c.energy, (1.0 - seaic::tank_guard_fraction) * H - 1e-18);
  }
  // Shared: the margin is added over the joints.
  seaic::EnergyTanks tanks(2);
  tanks.reset(Eigen::Vector2d::Constant(H / 2), seaic::TankPolicy::shared);
  Eigen::Vector2d out;
  seaic::VectorXb depleted(2);
  const Eigen::Vector2d tau(30.0, -20.0), still = Eigen::Vector2d::Zero(), heavy = Eigen::Vector2d::Constant(1e9);
  EXPECT_TRUE(tanks.gate(tau, still, heavy, eps, period, seaic::DepletedLaw::fade, out, depleted, delta));
  EXPECT_NEAR(out.cwiseAbs().sum() * 2 * delta, seaic::tank_guard_fraction * H, 1e-9 * H);
}

// The 1-DOF controller follows the arm's rules: no reference, a reference out of reach and a state that overflows
// each give a fault with its code and zero force (it used to give −10 N, and −1e201 N at ẋ = 1e200).
TEST(OneDofController, FaultsLikeTheArmsController) {
  seaic::OneDofParams p;
  seaic::OneDofController c(p);
  c.reset(0.1);
  EXPECT_EQ(c.step(0.1, 0.0), 0.0);
  EXPECT_TRUE(c.telemetry().fault);
  EXPECT_EQ(c.telemetry().fault_code, seaic::Fault::no_reference);
  c.set_reference(0.2);  // not latched: the next step works
  EXPECT_NEAR(c.step(0.1, 0.0), p.stiffness * 0.1, 1e-12);
  EXPECT_FALSE(c.telemetry().fault);
  EXPECT_EQ(c.telemetry().fault_code, seaic::Fault::none);

  struct Case {
    double x_d, x, xd;
    seaic::Fault why;
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (const Case& k :
       {Case{1e200, 0.0, 0.0, seaic::Fault::invalid_reference},
        Case{std::nan(""), 0.0, 0.0, seaic::Fault::nonfinite_reference},
        Case{0.0, 0.0, inf, seaic::Fault::nonfinite_state}, Case{0.0, 0.0, 1e200, seaic::Fault::nonfinite_output},
        Case{0.0, 1e200, 0.0, seaic::Fault::nonfinite_output}}) {
    c.reset(0.0);
    c.set_reference(k.x_d);
    EXPECT_EQ(c.step(k.x, k.xd), 0.0) << k.x_d << " " << k.x << " " << k.xd;
    EXPECT_TRUE(c.telemetry().fault);
    EXPECT_EQ(c.telemetry().fault_code, k.why) << seaic::to_string(c.telemetry().fault_code);
    c.set_reference(0.0);  // latched until reset
    EXPECT_EQ(c.step(0.0, 0.0), 0.0);
    EXPECT_EQ(c.telemetry().fault_code, k.why);
  }
  c.reset(0.0);
  c.set_reference(0.0);
  EXPECT_EQ(c.step(0.0, 0.0), 0.0);
  EXPECT_FALSE(c.telemetry().fault);
}
