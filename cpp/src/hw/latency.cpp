#include "seaic/hw/latency.hpp"

#include <cmath>

namespace seaic::hw {

void LatencyHistogram::add(double seconds) noexcept {
  if (!(seconds >= 0.0)) seconds = 0.0;  // a clock that went back, or NaN: counted as no time
  const double bin = std::floor(seconds / bin_width);
  const int i = bin >= bins - 1 ? bins - 1 : static_cast<int>(bin);
  ++counts_[static_cast<std::size_t>(i)];
  ++count_;
  if (seconds > max_) max_ = seconds;
}

void LatencyHistogram::clear() noexcept {
  counts_.fill(0);
  count_ = 0;
  max_ = 0;
}

double LatencyHistogram::percentile(double p) const noexcept {
  if (count_ == 0) return 0.0;
  const double clamped = p < 0.0 ? 0.0 : (p > 100.0 ? 100.0 : p);
  // The smallest bin whose cumulative count reaches ceil(p/100 · count) (at least 1).
  const double exact = clamped / 100.0 * static_cast<double>(count_);
  auto rank = static_cast<std::uint64_t>(std::ceil(exact - 1e-9 * (exact > 1.0 ? exact : 1.0)));  // 99.9 % of 1000: 999
  if (rank == 0) rank = 1;
  std::uint64_t seen = 0;
  for (int i = 0; i < bins; ++i) {
    seen += counts_[static_cast<std::size_t>(i)];
    if (seen >= rank) {
      const double edge = (i + 1) * bin_width;
      return i == bins - 1 || edge > max_ ? max_ : edge;
    }
  }
  return max_;
}

}  // namespace seaic::hw
