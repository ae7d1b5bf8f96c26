#include "seaic/hw/fri_remote.hpp"

#include <cmath>
#include <limits>

#include "seaic/errors.hpp"

namespace seaic::hw {
namespace {

bool at_least(fri::Quality q, fri::Quality minimum) {
  // On the wire −1 (invalid) is 0xFFFF: compare the valid range only.
  const auto v = static_cast<std::uint16_t>(q);
  return v <= static_cast<std::uint16_t>(fri::Quality::perfect) && v >= static_cast<std::uint16_t>(minimum);
}

}  // namespace

FriRemote::FriRemote(const FriRemoteConfig& config)
    : config_(config),
      q_(Eigen::VectorXd::Zero(fri::joints)),
      q_previous_(Eigen::VectorXd::Zero(fri::joints)),
      qd_(Eigen::VectorXd::Zero(fri::joints)) {
  if (!(config.velocity_time_constant >= 0.0 && config.velocity_time_constant < 1.0))
    throw InvalidParameter("velocity_time_constant", "must be in [0, 1) s");
  if (!at_least(config.minimum_quality, fri::Quality::unacceptable))
    throw InvalidParameter("minimum_quality", "must be a valid quality (unacceptable .. perfect)");
  reset();
}

void FriRemote::reset() noexcept {
  has_measurement_ = false;
  counters_ = FriCounters{};
  q_.setZero();
  qd_.setZero();
  time_ = 0.0;
  measurement_ = fri::new_measurement();
}

bool FriRemote::receive(const std::uint8_t* bytes, std::size_t size) noexcept {
  ++counters_.received;
  switch (fri::decode(bytes, size, incoming_)) {
    case fri::DecodeStatus::ok: break;
    case fri::DecodeStatus::foreign: ++counters_.foreign; return false;
    case fri::DecodeStatus::too_short:
    case fri::DecodeStatus::wrong_size: ++counters_.malformed; return false;
  }
  const std::uint16_t sequence = incoming_.header.send_sequence;
  int gap = 0;
  if (has_measurement_) {
    gap = fri::sequence_gap(sequence, measurement_.header.send_sequence);
    if (gap == 0) {
      ++counters_.out_of_order;
      return false;
    }
    counters_.lost += static_cast<std::uint64_t>(gap - 1);
  }
  const bool first = !has_measurement_;
  const double previous_stamp = measurement_.interface.timestamp;
  measurement_ = incoming_;
  has_measurement_ = true;
  ++counters_.accepted;
  q_previous_ = q_;
  bool finite = true;
  for (int i = 0; i < fri::joints; ++i) {
    q_(i) = measurement_.data.measured_joint_position[static_cast<std::size_t>(i)];
    finite &= std::isfinite(q_(i));
  }
  // The time since the last measurement: the sequence counts times the KRC's fixed period. Not the timestamps'
  // difference: they are float32, whose step is 61 µs at 1000 s and 2 ms after 4.5 h of the KRC's clock (the
  // difference of two would be 0 or twice the period). The timestamps only where the period is not given.
  double dt = static_cast<double>(gap) * period();
  if (!(dt > 0.0) || !std::isfinite(dt)) dt = measurement_.interface.timestamp - previous_stamp;
  time_ = first ? measurement_.interface.timestamp : time_ + (dt > 0.0 && std::isfinite(dt) ? dt : 0.0);
  if (!finite) ++counters_.not_finite;
  if (first || !finite || !q_previous_.allFinite()) {
    qd_.setZero();
    if (!finite) qd_.setConstant(std::numeric_limits<double>::quiet_NaN());  // no estimate: the step faults
  } else {
    estimate_velocity(dt);
  }
  return true;
}

void FriRemote::estimate_velocity(double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) {  // no time base at all: hold the last estimate
    return;
  }
  const double tau = config_.velocity_time_constant;
  const double a = tau / (tau + dt);
  for (int i = 0; i < fri::joints; ++i) qd_(i) = a * qd_(i) + (1.0 - a) * (q_(i) - q_previous_(i)) / dt;
}

double FriRemote::period() const noexcept {
  if (!has_measurement_) return std::numeric_limits<double>::quiet_NaN();
  return measurement_.interface.measurement_period;
}

bool FriRemote::commandable() const noexcept {
  return has_measurement_ && measurement_.interface.state == fri::InterfaceState::command &&
         at_least(measurement_.interface.quality, config_.minimum_quality);
}

bool FriRemote::applies_torque() const noexcept {
  return has_measurement_ && measurement_.interface.state == fri::InterfaceState::command &&
         at_least(measurement_.interface.quality, fri::Quality::bad);
}

const std::array<std::uint8_t, fri::command_size>& FriRemote::answer(
    const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept {
  fri::CommandData& c = command_.command;
  c.flags = fri::command_flags::joint_position | fri::command_flags::joint_torque |
            fri::command_flags::joint_stiffness | fri::command_flags::joint_damping;
  command_.header.reflected_sequence = has_measurement_ ? measurement_.header.send_sequence : 0;
  ++command_.header.send_sequence;
  command_.krl = measurement_.krl;  // the KRL exchange is mirrored (the KRC's program reads what it wrote)
  const bool send = applies_torque() && torque.size() == fri::joints && torque.allFinite() &&
                    torque.cwiseAbs().maxCoeff() <= std::numeric_limits<float>::max();  // a float holds it
  for (std::size_t i = 0; i < static_cast<std::size_t>(fri::joints); ++i) {
    c.joint_position[i] = measurement_.data.measured_joint_position[i];
    c.joint_stiffness[i] = 0.0f;
    c.joint_damping[i] = 0.0f;
    c.added_joint_torque[i] = send ? static_cast<float>(torque(static_cast<Eigen::Index>(i))) : 0.0f;
  }
  ++counters_.answered;
  if (send) ++counters_.commanded;
  fri::encode(command_, command_bytes_);
  return command_bytes_;
}

}  // namespace seaic::hw
