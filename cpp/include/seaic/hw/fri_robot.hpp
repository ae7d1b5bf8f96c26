// seaic: the KUKA LWR 4+ through FRI 1.0 as a RobotInterface (a UDP socket and a FriRemote).
#pragma once

#include <array>
#include <cstdint>

#include "seaic/hw/fri_remote.hpp"
#include "seaic/hw/robot_interface.hpp"
#include "seaic/hw/udp.hpp"

namespace seaic::hw {

/// The remote's end of FRI 1.0 on a UDP port: every measurement datagram is answered, to the address it came from,
/// by the next send_torque() (FriRemote::answer). The session belongs to one KRC: the `krc` given, or else the sender
/// of the first measurement that may be commanded (FriRemote::commandable); until then a measurement from a new
/// sender starts a new sequence (FriRemote::resynchronize). From then on datagrams from any other address are
/// counted (foreign_senders()) and dropped unread, so that a stray or replayed datagram cannot take the session over.
/// Datagrams that FriRemote refuses are counted and not answered. quality: the share of the last 100 accepted
/// measurements that came without a gap.
class FriRobot final : public RobotInterface {
 public:
  /// Binds `port` on `address` (0: every interface). @throws std::system_error if the port cannot be bound;
  /// InvalidParameter from FriRemote's config.
  /// @param krc the KRC's address, or port 0 for the first sender's.
  explicit FriRobot(std::uint16_t port, std::uint32_t address = 0, const FriRemoteConfig& config = {},
                    const Endpoint& krc = {});

  int dof() const noexcept override { return fri::joints; }
  bool compensates_gravity() const noexcept override { return true; }
  WaitStatus wait_for_state(double timeout, RobotState& state) noexcept override;
  bool send_torque(const Eigen::Ref<const Eigen::VectorXd>& torque) noexcept override;
  double period() const noexcept override { return remote_.period(); }
  double communication_quality() const noexcept override;
  void stop() noexcept override { stopped_ = true; }

  const FriRemote& remote() const noexcept { return remote_; }
  std::uint16_t port() const noexcept { return socket_.port(); }
  /// The KRC's address (the last accepted measurement's sender).
  const Endpoint& krc() const noexcept { return krc_; }
  /// Datagrams too large for a measurement (counted by FriRemote as malformed as well).
  std::uint64_t truncated() const noexcept { return truncated_; }
  /// Datagrams from another address than the session's KRC (dropped unread).
  std::uint64_t foreign_senders() const noexcept { return foreign_senders_; }

 private:
  UdpSocket socket_;
  FriRemote remote_;
  std::array<std::uint8_t, 2048> buffer_{};
  Endpoint krc_;
  Eigen::VectorXd none_;                // size 0: an answer without torque
  std::array<bool, 100> recent_gap_{};  // per accepted measurement: did a gap precede it (ring)
  std::size_t recent_at_ = 0, recent_count_ = 0, recent_gaps_ = 0;
  std::uint64_t truncated_ = 0, foreign_senders_ = 0;
  bool krc_fixed_ = false;
  bool answered_ = true, stopped_ = false;
};

}  // namespace seaic::hw
