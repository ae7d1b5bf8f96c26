#include "seaic/hw/fri.hpp"

#include <cstring>
#include <type_traits>

namespace seaic::hw::fri {
namespace {

// Little-endian writer and reader over a fixed buffer. Each datagram's field order is written once (the
// *_fields functions below) and walked by both, so that encode and decode cannot disagree on the layout.
class Writer {
 public:
  explicit Writer(std::uint8_t* out) : out_(out) {}
  void operator()(std::uint16_t v) { put(v, 2); }
  void operator()(std::uint32_t v) { put(v, 4); }
  void operator()(std::int32_t v) { put(static_cast<std::uint32_t>(v), 4); }
  void operator()(float v) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, 4);
    put(bits, 4);
  }
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void operator()(E v) {
    (*this)(static_cast<std::underlying_type_t<E>>(v));
  }
  template <typename T, std::size_t N>
  void operator()(const std::array<T, N>& a) {
    for (const T& v : a) (*this)(v);
  }
  std::size_t written() const { return at_; }

 private:
  void put(std::uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) out_[at_++] = static_cast<std::uint8_t>(v >> (8 * i));
  }
  std::uint8_t* out_;
  std::size_t at_ = 0;
};

class Reader {
 public:
  explicit Reader(const std::uint8_t* in) : in_(in) {}
  void operator()(std::uint16_t& v) { v = static_cast<std::uint16_t>(get(2)); }
  void operator()(std::uint32_t& v) { v = get(4); }
  void operator()(std::int32_t& v) { v = static_cast<std::int32_t>(get(4)); }
  void operator()(float& v) {
    const std::uint32_t bits = get(4);
    std::memcpy(&v, &bits, 4);
  }
  template <typename E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  void operator()(E& v) {
    std::underlying_type_t<E> raw{};
    (*this)(raw);
    v = static_cast<E>(raw);
  }
  template <typename T, std::size_t N>
  void operator()(std::array<T, N>& a) {
    for (T& v : a) (*this)(v);
  }

 private:
  std::uint32_t get(int bytes) {
    std::uint32_t v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint32_t>(in_[at_++]) << (8 * i);
    return v;
  }
  const std::uint8_t* in_;
  std::size_t at_ = 0;
};

// The field order of each record (friComm.h's), for a Writer (const records) and a Reader.
template <typename IO, typename H>
void header_fields(IO& io, H& h) {
  io(h.send_sequence), io(h.reflected_sequence), io(h.packet_size), io(h.datagram_id);
}
template <typename IO, typename K>
void krl_fields(IO& io, K& k) {
  io(k.real), io(k.integer), io(k.flags), io(k.fill);
}
template <typename IO, typename M>
void measurement_fields(IO& io, M& m) {
  header_fields(io, m.header);
  krl_fields(io, m.krl);
  auto& i = m.interface;
  io(i.timestamp), io(i.state), io(i.quality), io(i.measurement_period), io(i.command_period), io(i.safety_limits);
  io(i.statistics.answer_rate), io(i.statistics.latency), io(i.statistics.jitter), io(i.statistics.miss_rate);
  io(i.statistics.miss_counter);
  auto& r = m.robot;
  io(r.power), io(r.control), io(r.error), io(r.warning), io(r.temperature);
  auto& d = m.data;
  io(d.measured_joint_position), io(d.measured_cartesian_pose), io(d.commanded_joint_position);
  io(d.commanded_joint_position_offset), io(d.commanded_cartesian_pose), io(d.commanded_cartesian_pose_offset);
  io(d.measured_joint_torque), io(d.estimated_external_joint_torque), io(d.estimated_external_tcp_wrench);
  io(d.jacobian), io(d.mass_matrix), io(d.gravity);
}
template <typename IO, typename C>
void command_fields(IO& io, C& c) {
  header_fields(io, c.header);
  krl_fields(io, c.krl);
  auto& d = c.command;
  io(d.flags), io(d.joint_position), io(d.cartesian_pose), io(d.added_joint_torque), io(d.added_tcp_wrench);
  io(d.joint_stiffness), io(d.joint_damping), io(d.cartesian_stiffness), io(d.cartesian_damping);
}

std::uint16_t read_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

// The header's checks, common to both directions: enough bytes, the id, then the size (byte count and field).
DecodeStatus check(const std::uint8_t* bytes, std::size_t size, std::uint16_t id, std::size_t expected) {
  if (bytes == nullptr || size < header_size) return DecodeStatus::too_short;
  if (read_u16(bytes + 6) != id) return DecodeStatus::foreign;
  if (size != expected || read_u16(bytes + 4) != expected) return DecodeStatus::wrong_size;
  return DecodeStatus::ok;
}

}  // namespace

const char* to_string(DecodeStatus status) noexcept {
  switch (status) {
    case DecodeStatus::ok: return "ok";
    case DecodeStatus::too_short: return "too_short";
    case DecodeStatus::foreign: return "foreign";
    case DecodeStatus::wrong_size: return "wrong_size";
  }
  return "unknown";
}

void encode(const Measurement& m, std::array<std::uint8_t, measurement_size>& bytes) noexcept {
  Writer w(bytes.data());
  measurement_fields(w, m);
}

void encode(const Command& c, std::array<std::uint8_t, command_size>& bytes) noexcept {
  Writer w(bytes.data());
  command_fields(w, c);
}

DecodeStatus decode(const std::uint8_t* bytes, std::size_t size, Measurement& out) noexcept {
  const DecodeStatus s = check(bytes, size, measurement_id, measurement_size);
  if (s != DecodeStatus::ok) return s;
  Reader r(bytes);
  measurement_fields(r, out);
  return s;
}

DecodeStatus decode(const std::uint8_t* bytes, std::size_t size, Command& out) noexcept {
  const DecodeStatus s = check(bytes, size, command_id, command_size);
  if (s != DecodeStatus::ok) return s;
  Reader r(bytes);
  command_fields(r, out);
  return s;
}

Measurement new_measurement() noexcept {
  Measurement m;
  m.header.packet_size = static_cast<std::uint16_t>(measurement_size);
  m.header.datagram_id = measurement_id;
  return m;
}

Command new_command() noexcept {
  Command c;
  c.header.packet_size = static_cast<std::uint16_t>(command_size);
  c.header.datagram_id = command_id;
  return c;
}

}  // namespace seaic::hw::fri
