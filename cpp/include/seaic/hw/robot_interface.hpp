// seaic: what a robot gives a control loop and takes from it, whatever the link (FRI, libfranka, a simulator).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace seaic::hw {

/// Whether the robot takes the torque now.
enum class Commanding : std::uint8_t {
  ready,     ///< the robot applies the torque and the link is good enough for the task
  degraded,  ///< the robot applies the torque but the link is below the quality set: brake and hold
  off,       ///< the robot ignores the torque (monitor mode, not started, stopped)
};

/// One state of the robot. SI units: rad, rad/s, s.
struct RobotState {
  double time = 0;  ///< the robot's clock, s
  Eigen::VectorXd q, qd;
  Commanding commanding = Commanding::off;
};

/// What wait_for_state() found.
enum class WaitStatus : std::uint8_t {
  state,    ///< a new state (written)
  timeout,  ///< none within the timeout: the robot holds what it was sent last (as FRI and libfranka do)
  error,    ///< the link failed
};

/// A robot's link. wait_for_state(), send_torque() and the accessors are noexcept and allocation-free: they run
/// in the loop. The torque is what the robot adds to its own control; robots that compensate gravity themselves
/// (compensates_gravity()) take it without Ĝ(q), so the controller's gravity_compensation must be off for them.
class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  /// Joints.
  virtual int dof() const noexcept = 0;
  /// True if the robot adds gravity compensation itself (FRI's KRC, libfranka).
  virtual bool compensates_gravity() const noexcept = 0;
  /// Waits up to `timeout` s for the next state, written into `state` (q, qd of size dof()).
  virtual WaitStatus wait_for_state(double timeout, RobotState& state) noexcept = 0;
  /// Answers the last state with `torque` (dof() values, N·m). @return false if it could not be sent.
  virtual bool send_torque(const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept = 0;
  /// The nominal period, s (NaN before the first state).
  virtual double period() const noexcept = 0;
  /// The link's quality in [0, 1]: the share of recent states that came in order and on time.
  virtual double communication_quality() const noexcept = 0;
  /// Ends the session from the host's side (later states are not answered with torque).
  virtual void stop() noexcept = 0;
};

}  // namespace seaic::hw
