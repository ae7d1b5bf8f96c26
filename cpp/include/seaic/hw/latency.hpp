// seaic: latency percentiles of a real-time loop without allocating in it.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>

namespace seaic::hw {

/// The monotonic clock (std::chrono::steady_clock), s: what the loop's waits and timings read. noexcept.
inline double monotonic_seconds() noexcept {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// A histogram of durations in 0.1 µs bins up to 10 ms (beyond: the last bin, the maximum kept exactly): add() is
/// noexcept and allocation-free; percentile() reads the bins (to 0.1 µs below 10 ms).
class LatencyHistogram {
 public:
  static constexpr double bin_width = 1e-7;  ///< s
  static constexpr int bins = 100000;        ///< 10 ms

  void add(double seconds) noexcept;
  void clear() noexcept;
  std::uint64_t count() const noexcept { return count_; }
  /// The largest duration added, s (0 when none).
  double max() const noexcept { return max_; }
  /// The p-th percentile (p in [0, 100]), s: the upper edge of the bin holding it (max() when it is in the last);
  /// 0 when nothing was added.
  double percentile(double p) const noexcept;

 private:
  std::array<std::uint32_t, bins> counts_{};
  std::uint64_t count_ = 0;
  double max_ = 0;
};

}  // namespace seaic::hw
