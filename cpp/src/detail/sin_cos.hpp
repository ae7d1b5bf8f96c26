// seaic (internal): the sines and cosines of a vector of joint angles, for the passes' joint rotations.
//
// libm's sincos is exact to within an ulp for every double, at about 40 cycles a call, with a call per joint
// and per pass; an arm's angles are small. Here x = k π/2 + r with |r| ≤ π/4 (Cody-Waite: π/2 in three parts,
// the first two with 33 significant bits, so k·P1 and k·P2 are exact for |k| < 2^20), then the Taylor series of
// sin r to r¹⁷ and of cos r to r¹⁸, whose truncation error on |r| ≤ π/4 is below 1e-19 (|r|¹⁹/19!). The loop has
// no branch, so it vectorizes; angles beyond ±1e5 rad, NaN and ±∞ go to std::sin and std::cos instead. The
// agreement with std::sin and std::cos is measured by tests/cpp/test_robot_data.cpp (SinCos).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace seaic::fast {

/// The largest |x| the series path takes (beyond it: std::sin and std::cos).
constexpr double kSinCosRange = 1e5;

/// s[i] = sin x[i], c[i] = cos x[i] for i < n.
inline void sin_cos(const double* x, int n, double* s, double* c) noexcept {
  bool in_range = true;
  for (int i = 0; i < n; ++i) in_range &= std::abs(x[i]) <= kSinCosRange;  // false for NaN
  if (!in_range) {
    for (int i = 0; i < n; ++i) s[i] = std::sin(x[i]), c[i] = std::cos(x[i]);
    return;
  }
  constexpr double two_over_pi = 0.6366197723675814;  // 2/π rounded: only picks k, any rounding of it is fine
  constexpr double P1 = 0x1.921fb544p+0, P2 = 0x1.0b4611a6p-34, P3 = 0x1.3198a2e037073p-69;  // π/2 = P1 + P2 + P3
  constexpr double round_shift = 0x1.8p52;  // adding and subtracting it rounds to the nearest integer
  for (int i = 0; i < n; ++i) {
    const double shifted = x[i] * two_over_pi + round_shift;  // its low mantissa bits: k in two's complement
    const double k = shifted - round_shift;
    const double r = ((x[i] - k * P1) - k * P2) - k * P3;
    const double z = r * r;
    // Horner's form of the series, the coefficients ±1/n!.
    const double sin_r =
        r + r * z *
                (-1.0 / 6 +
                 z * (1.0 / 120 +
                      z * (-1.0 / 5040 +
                           z * (1.0 / 362880 +
                                z * (-1.0 / 39916800 + z * (1.0 / 6227020800 + z * (-1.0 / 1307674368000 +
                                                                                    z * (1.0 / 355687428096000))))))));
    const double cos_r =
        1.0 +
        z * (-0.5 + z * (1.0 / 24 +
                         z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800 +
                                                                   z * (1.0 / 479001600 +
                                                                        z * (-1.0 / 87178291200 +
                                                                             z * (1.0 / 20922789888000 +
                                                                                  z * (-1.0 / 6402373705728000)))))))));
    // The quadrant k mod 4: (sin, cos) of r + kπ/2 are (s, c), (c, −s), (−s, −c), (−c, s). Selected and signed on
    // the bits, without branches (so the loop vectorizes).
    std::uint64_t k_bits, sin_bits, cos_bits;
    std::memcpy(&k_bits, &shifted, sizeof k_bits);
    std::memcpy(&sin_bits, &sin_r, sizeof sin_bits);
    std::memcpy(&cos_bits, &cos_r, sizeof cos_bits);
    const std::uint64_t swap = 0 - (k_bits & 1);  // all ones for odd quadrants
    const std::uint64_t sign_of_sin = (k_bits & 2) << 62, sign_of_cos = ((k_bits ^ (k_bits >> 1)) & 1) << 63;
    const std::uint64_t s_bits = ((cos_bits & swap) | (sin_bits & ~swap)) ^ sign_of_sin;
    const std::uint64_t c_bits = ((sin_bits & swap) | (cos_bits & ~swap)) ^ sign_of_cos;
    std::memcpy(&s[i], &s_bits, sizeof s_bits);
    std::memcpy(&c[i], &c_bits, sizeof c_bits);
  }
}

}  // namespace seaic::fast
