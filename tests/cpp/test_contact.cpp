// Contact awareness: the momentum observer against closed forms on the exact-model plant, the TCP wrench, the
// detection and each reaction, the wrench feedforward, and the parameters' checks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <kdl/chainexternalwrenchestimator.hpp>

#include "plant.hpp"
#include "seaic/control/contact.hpp"
#include "seaic/control/controller.hpp"
#include "seaic/model/algorithms.hpp"
#include "test_util.hpp"

using seaic::ContactParams;
using seaic::ContactReaction;
using seaic::Controller;
using seaic::ControllerParams;
using seaic::RobotData;
using seaic::RobotModel;

namespace {

// ½ q̇ᵀ (∂M/∂q_i) q̇, the closed form of (Cᵀq̇)_i, by central differences of M along each coordinate.
Eigen::VectorXd coriolis_transpose_by_coordinates(const RobotModel& m, const Eigen::VectorXd& q,
                                                  const Eigen::VectorXd& qd) {
  RobotData d(m);
  Eigen::VectorXd out(m.dof());
  const double h = 1e-6;
  for (int i = 0; i < m.dof(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    d.compute_all(qp);
    const Eigen::MatrixXd Mp = d.mass_matrix;
    d.compute_all(qm);
    out(i) = 0.5 * qd.dot((Mp - d.mass_matrix) * qd) / (2 * h);
  }
  return out;
}

ControllerParams held_params(int n, double gain) {
  ControllerParams p = ControllerParams::paper(n);
  p.contact.observer_gain = gain;
  return p;
}

}  // namespace

TEST(MomentumObserver, CoriolisTransposeMatchesItsClosedForm) {
  std::mt19937 rng(3);
  const RobotModel lwr = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  const RobotModel chain = RobotModel::from_urdf_string(seaic_test::random_chain_urdf(rng, 5), "base", "l5");
  std::normal_distribution<double> n01(0, 1);
  double worst = 0;
  for (const RobotModel* m : {&lwr, &chain}) {
    seaic::MomentumObserver obs(*m);
    RobotData d(*m);
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = seaic_test::random_q(*m, rng);
      const Eigen::VectorXd qd = Eigen::VectorXd::NullaryExpr(m->dof(), [&](Eigen::Index) { return n01(rng); });
      d.compute_all(q);
      obs.reset();
      ASSERT_TRUE(obs.update(d, q, qd, Eigen::VectorXd::Zero(m->dof()), true, 1e-3, 50.0));
      const Eigen::VectorXd expected = coriolis_transpose_by_coordinates(*m, q, qd);
      const double err = (obs.coriolis_transpose_torques() - expected).norm() / std::max(1.0, expected.norm());
      worst = std::max(worst, err);
    }
  }
  std::cout << "[observer] C^T qd against 1/2 qd^T dM/dq_i qd: max relative error " << worst << "\n";
  EXPECT_LT(worst, 1e-6);
}

// A constant external joint torque on the exact-model plant while the controller holds the arm: the estimate
// follows the discrete first-order lag r(k) = τ_ext (1 − (1 − K_O Δt)^k) (the plant's integration error aside).
TEST(MomentumObserver, FollowsTheFirstOrderLagOnTheExactPlant) {
  const RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  const double gain = 50.0, dt = 1e-3;
  Controller c(m, held_params(7, gain));
  seaic_test::ExactPlant plant(m, true);
  plant.q = seaic_test::elbow_low();
  RobotData d(m);
  c.set_reference(seaic::forward_kinematics(m, d, plant.q));
  c.reset(plant.q);
  d.compute_all(plant.q);
  Eigen::Matrix<double, 6, 1> F;
  F << 0.0, -10.0, 5.0, 0.0, 0.0, 0.0;  // [f; m] in base coordinates: 10 N along −y, 5 N up
  const Eigen::VectorXd tau_ext = d.jacobian.transpose() * F;
  double worst = 0, worst_late = 0;
  for (int k = 0; k <= 400; ++k) {
    const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
    const Eigen::VectorXd expected = tau_ext * (1.0 - std::pow(1.0 - gain * dt, k));
    const double err = (c.telemetry().external_torque - expected).norm() / tau_ext.norm();
    worst = std::max(worst, err);
    if (k >= 100) worst_late = std::max(worst_late, err);  // after 5 time constants
    ASSERT_TRUE(plant.advance(tau, dt, 10, tau_ext));
  }
  std::cout << "[observer] exact plant, constant tau_ext: max error against the closed-form lag " << worst
            << " of |tau_ext| (after 5 time constants " << worst_late << ")\n";
  EXPECT_LT(worst, 2e-3);
}

TEST(MomentumObserver, TipWrenchRecoversAKnownWrench) {
  const RobotModel m = seaic_test::lwr4();
  RobotData d(m);
  d.compute_all(seaic_test::elbow_low());
  seaic::Vector6d W_base;  // [f; m] base
  W_base << 3.0, -10.0, 5.0, 0.5, -0.2, 0.1;
  const Eigen::VectorXd tau = d.jacobian.transpose() * W_base;
  const seaic::Vector6d W = seaic::tip_wrench_from_torque(d.jacobian, d.tip_pose, tau, 1e-8);
  const Eigen::Matrix3d Rt = d.tip_pose.topLeftCorner<3, 3>().transpose();
  EXPECT_LT((W.tail<3>() - Rt * W_base.head<3>()).norm(), 1e-8);  // f in tip coordinates
  EXPECT_LT((W.head<3>() - Rt * W_base.tail<3>()).norm(), 1e-8);  // m
  // Stretched out (singular): finite and bounded by the damping.
  d.compute_all(Eigen::VectorXd::Zero(7));
  const seaic::Vector6d Ws = seaic::tip_wrench_from_torque(d.jacobian, d.tip_pose, tau, 0.01);
  EXPECT_TRUE(Ws.allFinite());
}

// Each reaction on the exact plant: a constant 20 N tip force from 0.2 s; detection on ‖f_ext‖ > 5 N.
TEST(Contact, DetectionAndEachReaction) {
  const RobotModel m = seaic_test::lwr4().with_armature(seaic_test::lwr4_drive_inertia());
  for (ContactReaction reaction :
       {ContactReaction::none, ContactReaction::lower_limits, ContactReaction::retract, ContactReaction::stop}) {
    ControllerParams p = held_params(7, 100.0);
    p.contact.force_threshold = 5.0;
    p.contact.reaction = reaction;
    p.contact.contact_E_max = 0.2;
    p.contact.contact_P_max = 0.5;
    Controller c(m, p);
    seaic_test::ExactPlant plant(m, true);
    plant.q = seaic_test::elbow_low();
    RobotData d(m);
    const Eigen::Matrix4d H0 = seaic::forward_kinematics(m, d, plant.q);
    c.set_reference(H0);
    c.reset(plant.q);
    const Eigen::Vector3d force(0.0, 20.0, 0.0);
    double detected = NAN;
    bool lowered = false, stopped = false;
    double lowest_lambda = 1;
    for (int k = 0; k < 1500; ++k) {
      const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
      const seaic::Telemetry& t = c.telemetry();
      ASSERT_FALSE(t.status.fault);
      if (t.status.contact && std::isnan(detected)) detected = t.contact_time;
      if (reaction == ContactReaction::lower_limits && t.status.contact) {
        lowered |= t.status.contact_reaction_active;
        if (t.kinetic_energy < 0.2) EXPECT_LE(t.total_energy, 0.2 * (1 + 1e-9)) << "step " << k;
      }
      if (reaction == ContactReaction::stop && t.status.contact_reaction_active) {
        stopped = true;
        lowest_lambda = std::min(lowest_lambda, t.energy_scale);
      }
      Eigen::VectorXd tau_ext = Eigen::VectorXd::Zero(7);
      if (k >= 200) {
        d.compute_all(plant.q);
        tau_ext = d.jacobian.topRows<3>().transpose() * force;
      }
      ASSERT_TRUE(plant.advance(tau, 1e-3, 10, tau_ext));
    }
    ASSERT_FALSE(std::isnan(detected)) << seaic::to_string(reaction);
    EXPECT_GT(detected, 0.2 - 1e-9);
    EXPECT_LT(detected, 0.2 + 0.02) << seaic::to_string(reaction);  // within 20 ms of the onset
    if (reaction == ContactReaction::lower_limits) EXPECT_TRUE(lowered);
    if (reaction == ContactReaction::stop) {
      EXPECT_TRUE(stopped);
      EXPECT_EQ(lowest_lambda, 0.0);
    }
    if (reaction == ContactReaction::retract) {
      // The reference backed off along the force on the robot (+y): the tip was pushed and pulled that way.
      d.compute_all(plant.q);
      EXPECT_GT(d.tip_pose(1, 3) - H0(1, 3), 0.02);
      EXPECT_TRUE(c.telemetry().status.contact_reaction_active);
      ASSERT_TRUE(c.telemetry().status.contact);  // the force still acts
      c.release_contact();
      c.step(plant.q, plant.qd);
      EXPECT_TRUE(c.telemetry().status.contact);
      EXPECT_FALSE(c.telemetry().status.contact_reaction_active);  // released: no re-latch while it lasts
    }
    std::cout << "[contact] " << seaic::to_string(reaction) << ": detected " << (detected - 0.2) * 1e3
              << " ms after the onset\n";
  }
}

// W_ff against a wall: the tip pushes with the commanded force at rest; its power counts in P_c.
TEST(Contact, WrenchFeedforwardIsTheForceAtRestAndCountsInPower) {
  const RobotModel m = seaic_test::lwr4();
  ControllerParams p = ControllerParams::paper(7);
  p.wrench_feedforward << 0, 0, 0, 0, 0, 10.0;  // 10 N along the tip's z
  p.B = Eigen::MatrixXd::Identity(7, 7);        // light damping: the push's power exceeds P_max when moving
  Controller c(m, p);
  RobotData d(m);
  const Eigen::VectorXd q = seaic_test::elbow_low();
  c.set_reference(seaic::forward_kinematics(m, d, q));
  c.reset(q);
  c.step(q, Eigen::VectorXd::Zero(7));
  d.compute_all(q);
  seaic::Vector6d W;
  W.head<3>() = d.tip_pose.topLeftCorner<3, 3>() * Eigen::Vector3d(0, 0, 10.0);
  W.tail<3>().setZero();
  const Eigen::VectorXd expected = d.jacobian.transpose() * W;
  EXPECT_LT((c.telemetry().torque - c.telemetry().gravity_torque - expected).norm(), 1e-9);
  // Moving along the push: the feedforward's power is limited with the rest.
  const Eigen::VectorXd qd = 0.5 * expected.normalized();
  ASSERT_GT(expected.dot(qd) - qd.squaredNorm(), p.P_max);
  c.step(q, qd);
  EXPECT_LE(c.telemetry().controller_power, p.P_max * (1 + 1e-12));
  EXPECT_TRUE(c.telemetry().status.power_limit_active || c.telemetry().status.spring_power_limited);
}

TEST(Contact, ParametersAreCheckedByName) {
  auto rejected = [](void (*spoil)(ControllerParams&), const std::string& field) {
    ControllerParams p = ControllerParams::paper(7);
    spoil(p);
    try {
      p.validate(7);
      ADD_FAILURE() << "accepted a bad " << field;
    } catch (const seaic::InvalidParameter& e) {
      EXPECT_EQ(e.parameter(), field) << e.what();
    }
  };
  rejected([](ControllerParams& p) { p.contact.observer_gain = -1; }, "contact.observer_gain");
  rejected([](ControllerParams& p) { p.contact.observer_gain = 2000; }, "contact.observer_gain");   // K_O Δt > 1
  rejected([](ControllerParams& p) { p.contact.force_threshold = 5.0; }, "contact.observer_gain");  // no observer
  rejected(
      [](ControllerParams& p) {
        p.contact.observer_gain = 50;
        p.contact.reaction = ContactReaction::stop;
      },
      "contact.reaction");  // a reaction without a threshold
  rejected(
      [](ControllerParams& p) {
        p.contact.observer_gain = 50;
        p.contact.torque_threshold = Eigen::VectorXd::Constant(6, 1.0);
      },
      "contact.torque_threshold");
  rejected([](ControllerParams& p) { p.contact.release_ratio = 1.0; }, "contact.release_ratio");
  rejected(
      [](ControllerParams& p) {
        p.contact.observer_gain = 50;
        p.contact.force_threshold = 5.0;
        p.contact.reaction = ContactReaction::lower_limits;
        p.contact.contact_E_max = 5.0;  // > E_max
      },
      "contact.contact_E_max");
  ControllerParams small = ControllerParams::paper(7);
  small.E_max = 0.01;  // below the default contact_E_max: fine without lower_limits
  EXPECT_NO_THROW(small.validate(7));
  rejected([](ControllerParams& p) { p.contact.retract_distance = 0.0; }, "contact.retract_distance");
  rejected([](ControllerParams& p) { p.wrench_feedforward(2) = NAN; }, "wrench_feedforward");
}

// Why seaic has its own observer rather than KDL::ChainExternalWrenchEstimator (KDL 1.5, PR #311), measured on
// the same closed loop: KDL's works on the bare KDL chain, which has neither the model's armature (the drives'
// reflected inertia) nor a payload, and differentiates M(q) backwards in time; with the LWR 4+'s drives the
// estimate of a steady tip force is wrong by the drives' momentum whenever the arm moves.
TEST(MomentumObserver, AgainstKdlsExternalWrenchEstimator) {
#if defined(__SANITIZE_ADDRESS__)
  // KDL's estimator has an inline destructor that frees Eigen members its constructor allocated inside Debian's
  // liborocos-kdl; under AddressSanitizer the two sides disagree on Eigen's allocator (heap-buffer-overflow in
  // handmade_aligned_free): a build mismatch of the comparison's subject, not of seaic. The test runs unsanitized.
  GTEST_SKIP() << "KDL's estimator is not ASan-compatible as packaged";
#endif
  const RobotModel bare = seaic_test::lwr4();
  const RobotModel m = bare.with_armature(seaic_test::lwr4_drive_inertia());
  for (const RobotModel* plant_model : {&bare, &m}) {
    const double gain = 50.0, dt = 1e-3;
    ControllerParams p = held_params(7, gain);
    Controller c(*plant_model, p);
    seaic_test::ExactPlant plant(*plant_model, true);
    plant.q = seaic_test::elbow_low();
    RobotData d(*plant_model);
    const Eigen::Matrix4d H0 = seaic::forward_kinematics(*plant_model, d, plant.q);
    KDL::ChainExternalWrenchEstimator kdl(plant_model->chain(), KDL::Vector(0, 0, -9.81), 1.0 / dt, gain, 0.0);
    KDL::JntArray kq(7), kqd(7), ktau(7);
    kq.data = plant.q;
    kqd.data = plant.qd;
    ASSERT_EQ(kdl.setInitialMomentum(kq, kqd), 0);
    const Eigen::Vector3d force(0.0, -10.0, 0.0);
    double ours = 0, theirs = 0;
    Eigen::VectorXd held = Eigen::VectorXd::Zero(7);
    for (int k = 0; k <= 1500; ++k) {
      Eigen::Matrix4d H = H0;  // a moving reference: the arm accelerates
      H(1, 3) += 0.1 * std::sin(2 * M_PI * k * dt);
      c.set_reference(H);
      const Eigen::VectorXd tau = c.step(plant.q, plant.qd);
      d.compute_all(plant.q);
      kq.data = plant.q;
      kqd.data = plant.qd;
      ktau.data = held;  // the torque held over the period just ended
      KDL::Wrench w;
      ASSERT_GE(kdl.JntToExtWrench(kq, kqd, ktau, w), 0);
      if (k >= 500) {  // the force acts from step 300 on: well after 5 time constants
        const Eigen::Vector3d f_ours = d.tip_pose.topLeftCorner<3, 3>() * c.telemetry().external_wrench.tail<3>();
        const Eigen::Vector3d f_kdl =
            d.tip_pose.topLeftCorner<3, 3>() * Eigen::Vector3d(w.force.x(), w.force.y(), w.force.z());
        ours = std::max(ours, (f_ours - force).norm());
        theirs = std::max(theirs, (f_kdl - force).norm());
      }
      Eigen::VectorXd tau_ext = Eigen::VectorXd::Zero(7);
      if (k >= 300) tau_ext = d.jacobian.topRows<3>().transpose() * force;
      held = tau;
      ASSERT_TRUE(plant.advance(tau, dt, 10, tau_ext));
    }
    const bool drives = plant_model == &m;
    std::cout << "[observer vs KDL] " << (drives ? "with the drives' armature" : "bare links")
              << ", 10 N at the tip, arm moving: max error seaic " << ours << " N, KDL " << theirs << " N\n";
    EXPECT_LT(ours, 0.1);
    if (drives) EXPECT_GT(theirs, 10 * ours);  // the reason: KDL's chain does not know the armature
  }
}

// The contact unit on its own: detection with hysteresis, the retract latched at detection with its reference, held
// through the contact's end, released, and not latched again by the same contact.
TEST(ContactReactionState, DetectsWithHysteresisLatchesAndReleases) {
  seaic::ContactParams c;
  c.force_threshold = 10.0;
  c.release_ratio = 0.5;
  c.reaction = seaic::ContactReaction::retract;
  c.retract_distance = 0.05;
  seaic::ContactReactionState state;
  state.reset();
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(2), qd = Eigen::VectorXd::Zero(2);
  const seaic::Matrix3Xd J_v = seaic::Matrix3Xd::Zero(3, 2);
  Eigen::Matrix4d tip = Eigen::Matrix4d::Identity();
  tip(0, 3) = 0.3;
  seaic::Vector6d wrench = seaic::Vector6d::Zero();
  double E_max = 1.0, P_max = 2.0;
  wrench(5) = 12.0;  // 12 N along the tip's z (= base z here): a contact
  state.detect(c, tau, wrench, 0.25);
  EXPECT_TRUE(state.contact());
  EXPECT_DOUBLE_EQ(state.contact_time(), 0.25);
  EXPECT_FALSE(state.react(c, tip, J_v, qd, wrench, E_max, P_max));  // retract does not release the spring
  ASSERT_TRUE(state.latched());
  // The reference backs off 5 cm along the force on the robot: the inverse moves the tip's origin to −0.05 z.
  const Eigen::Vector4d origin = state.reference_inverse() * Eigen::Vector4d(0.3, 0.0, 0.0, 1.0);
  EXPECT_NEAR(origin(2), -0.05, 1e-15);
  EXPECT_EQ(E_max, 1.0);  // retract leaves the limits alone
  wrench(5) = 6.0;        // above release_ratio × 10 N: still in contact
  state.detect(c, tau, wrench, 0.26);
  EXPECT_TRUE(state.contact());
  EXPECT_DOUBLE_EQ(state.contact_time(), 0.25);
  state.release();  // released during the contact: no second latch until it ends
  state.react(c, tip, J_v, qd, wrench, E_max, P_max);
  EXPECT_FALSE(state.latched());
  wrench(5) = 4.0;  // below 5 N: the contact ends
  state.detect(c, tau, wrench, 0.27);
  EXPECT_FALSE(state.contact());
  state.react(c, tip, J_v, qd, wrench, E_max, P_max);
  wrench(5) = 11.0;  // a new contact latches again
  state.detect(c, tau, wrench, 0.30);
  state.react(c, tip, J_v, qd, wrench, E_max, P_max);
  EXPECT_TRUE(state.latched());
  EXPECT_DOUBLE_EQ(state.contact_time(), 0.30);
  // lower_limits lowers E_max and P_max while the contact lasts.
  c.reaction = seaic::ContactReaction::lower_limits;
  state.reset();
  state.detect(c, tau, wrench, 0.0);
  state.react(c, tip, J_v, qd, wrench, E_max, P_max);
  EXPECT_EQ(E_max, c.contact_E_max);
  EXPECT_EQ(P_max, c.contact_P_max);
}
