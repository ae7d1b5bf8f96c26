#include "seaic/hw/fri_robot.hpp"

#include "seaic/hw/latency.hpp"

namespace seaic::hw {

FriRobot::FriRobot(std::uint16_t port, std::uint32_t address, const FriRemoteConfig& config, const Endpoint& krc)
    : socket_(port, address), remote_(config), krc_(krc), krc_fixed_(krc.port != 0) {}

WaitStatus FriRobot::wait_for_state(double timeout, RobotState& state) noexcept {
  const double deadline = monotonic_seconds() + timeout;
  for (;;) {
    const double left = deadline - monotonic_seconds();
    const Received r = socket_.receive(buffer_.data(), buffer_.size(), left > 0.0 ? left : 0.0);
    if (r.status == ReceiveStatus::error) return WaitStatus::error;
    if (r.status == ReceiveStatus::timeout) return WaitStatus::timeout;
    if (krc_fixed_ && r.from != krc_) {
      ++foreign_senders_;
      if (!(monotonic_seconds() < deadline)) return WaitStatus::timeout;  // a flood must not hold off the watchdog
      continue;
    }
    if (!krc_fixed_ && remote_.has_measurement() && r.from != krc_) remote_.resynchronize();  // another sender
    if (r.size > buffer_.size()) ++truncated_;
    const std::uint64_t lost_before = remote_.counters().lost;
    // A truncated datagram keeps its full size: FriRemote refuses it from the header (wrong_size) unread.
    if (!remote_.receive(buffer_.data(), r.size)) {
      if (!(monotonic_seconds() < deadline)) return WaitStatus::timeout;
      continue;  // refused and counted: wait on for a measurement
    }
    const bool gap = remote_.counters().lost != lost_before;
    if (recent_count_ == recent_gap_.size())
      recent_gaps_ -= recent_gap_[recent_at_] ? 1 : 0;
    else
      ++recent_count_;
    recent_gap_[recent_at_] = gap;
    recent_gaps_ += gap ? 1 : 0;
    recent_at_ = (recent_at_ + 1) % recent_gap_.size();
    krc_ = r.from;
    krc_fixed_ = krc_fixed_ || remote_.commandable();
    answered_ = false;
    state.time = remote_.time();
    state.q = remote_.q();
    state.qd = remote_.qd();
    state.commanding = stopped_ || !remote_.applies_torque() ? Commanding::off
                       : remote_.commandable()               ? Commanding::ready
                                                             : Commanding::degraded;
    return WaitStatus::state;
  }
}

bool FriRobot::send_torque(const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept {
  if (answered_ || !remote_.has_measurement()) return false;  // one answer per measurement
  answered_ = true;
  const auto& bytes = stopped_ ? remote_.answer(none_) : remote_.answer(torque);
  return socket_.send(bytes.data(), bytes.size(), krc_);
}

double FriRobot::communication_quality() const noexcept {
  if (recent_count_ == 0) return 0.0;
  return 1.0 - static_cast<double>(recent_gaps_) / static_cast<double>(recent_count_);
}

}  // namespace seaic::hw
