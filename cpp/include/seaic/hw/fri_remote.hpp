// seaic: the remote side of a KUKA FRI 1.0 session, without the socket: measurement bytes in, the state the
// controller needs and the command bytes out.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "seaic/hw/fri.hpp"

namespace seaic::hw {

/// What a session counted since construction (or reset()).
struct FriCounters {
  std::uint64_t received = 0;      ///< datagrams handed to receive()
  std::uint64_t accepted = 0;      ///< new measurements (in sequence order)
  std::uint64_t malformed = 0;     ///< too short or mis-sized (fri::DecodeStatus::too_short, wrong_size)
  std::uint64_t foreign = 0;       ///< another datagram id
  std::uint64_t out_of_order = 0;  ///< a measurement whose sequence count is not after the last accepted one
  std::uint64_t lost = 0;          ///< measurements missing in the sequence between two accepted ones
  std::uint64_t not_finite = 0;    ///< accepted measurements with a NaN or Inf joint position (the step faults)
  std::uint64_t answered = 0;      ///< commands built by answer()
  std::uint64_t commanded = 0;     ///< of those, with a torque (command mode, quality ≥ minimum_quality)
};

/// The session's settings. SI units.
struct FriRemoteConfig {
  /// Joint velocity estimate q̇ from msrJntPos: a first-order low-pass of the difference quotient,
  /// q̇_k = a q̇_{k−1} + (1 − a)(q_k − q_{k−1})/Δt with a = τ/(τ + Δt) and Δt the sequence counts between the
  /// two measurements times desiredMsrSampleTime (the float32 timestamps' difference only where that is not given:
  /// their resolution is 2 ms after 4.5 h of the KRC's clock). The default τ = 0 is the raw quotient: its noise
  /// from the float32 positions (≈ 2.4e-7 rad at |q| ≤ π) is ≈ 5e-4 rad/s at 1 kHz, and its delay half a period.
  /// A filter's lag is not in the sampled-data damping bound: on the LWR without its drives' inertia a 0.5 ms
  /// filter destabilised the light wrist joints, where the raw quotient holds (docs/hardware.md).
  double velocity_time_constant = 0.0;  ///< τ, s (≥ 0; 0: the raw difference quotient)
  /// The least link quality at which the task may run (commandable()). The KRC applies the command from `bad` on
  /// in command mode (applies_torque()); between `bad` and this quality a host should brake and hold (ControlLoop
  /// starts a protective stop), not stop answering, since the arm would float in zero-stiffness joint impedance.
  fri::Quality minimum_quality = fri::Quality::ok;
};

/// The remote's half of FRI 1.0 for torque control (joint impedance mode, stiffness and damping 0, the torque in
/// addJntTrq, jntPos echoing msrJntPos; the KRC compensates gravity itself, so the controller's own must be off).
///
/// receive() decodes one datagram and refuses, counting each, what is short, mis-sized, foreign or out of order
/// (a late or duplicate sequence count); an accepted measurement updates q, the q̇ estimate and the time.
/// answer() builds the command for the last accepted measurement: its reflected sequence count is that
/// measurement's, and the torque goes out only while applies_torque(). Every function but the constructor is
/// noexcept and allocation-free.
class FriRemote {
 public:
  /// @throws InvalidParameter naming a bad setting.
  explicit FriRemote(const FriRemoteConfig& config = {});

  /// One datagram of `size` bytes. @return true if it is a new measurement (q(), qd(), time() updated).
  bool receive(const std::uint8_t* bytes, std::size_t size) noexcept;
  /// The command answering the last accepted measurement, with `torque` (n = 7, N·m, gravity excluded) added
  /// while applies_torque(), none otherwise or if `torque` is not 7 values a float holds (then not counted in
  /// FriCounters::commanded).
  /// Before any measurement: a command with reflected sequence 0 and no torque.
  const std::array<std::uint8_t, fri::command_size>& answer(const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept;

  /// The last accepted measurement, decoded.
  const fri::Measurement& measurement() const noexcept { return measurement_; }
  bool has_measurement() const noexcept { return has_measurement_; }
  /// msrJntPos, rad (7).
  const Eigen::VectorXd& q() const noexcept { return q_; }
  /// The q̇ estimate, rad/s (7); zero at the first measurement.
  const Eigen::VectorXd& qd() const noexcept { return qd_; }
  /// The KRC's time of the last measurement, s: the first measurement's timestamp, advanced by the sequence counts
  /// times the period (in double: the float32 timestamps lose their milliseconds after hours).
  double time() const noexcept { return time_; }
  /// The measurements' nominal period: desiredMsrSampleTime, s (NaN before any measurement).
  double period() const noexcept;
  /// Command mode and a quality ≥ minimum_quality (an invalid state or quality is neither): the task may run.
  bool commandable() const noexcept;
  /// Command mode and a quality ≥ bad: the KRC applies what answer() sends.
  bool applies_torque() const noexcept;
  const FriCounters& counters() const noexcept { return counters_; }
  const FriRemoteConfig& config() const noexcept { return config_; }
  /// Forgets the session (the next measurement is the first) and zeroes the counters.
  void reset() noexcept;
  /// The next measurement is taken as the first of a new sequence (another sender): counters and state are kept,
  /// the velocity estimate restarts from zero.
  void resynchronize() noexcept { has_measurement_ = false; }

 private:
  void estimate_velocity(double dt) noexcept;

  FriRemoteConfig config_;
  fri::Measurement measurement_ = fri::new_measurement();
  fri::Measurement incoming_ = fri::new_measurement();
  fri::Command command_ = fri::new_command();
  std::array<std::uint8_t, fri::command_size> command_bytes_{};
  Eigen::VectorXd q_, q_previous_, qd_;
  double time_ = 0.0;
  bool has_measurement_ = false;
  FriCounters counters_;
};

}  // namespace seaic::hw
