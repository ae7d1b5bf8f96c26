// seaic: the safety- and energy-aware impedance controller for a mass on a line (paper §III-A, §IV-A).
#pragma once

#include <optional>

#include "seaic/energy_tanks.hpp"

namespace seaic {

/// Parameters of OneDofController. Units: kg, N/m, N·s/m, J, W, s.
struct OneDofParams {
  double mass = 1.0;         ///< m of the moving mass, kg (> 0): for the kinetic energy ½ m ẋ²
  double stiffness = 100.0;  ///< k0, N/m (> 0)
  double damping = 10.0;     ///< b0, N·s/m (> 0)
  double E_max = 1.0;        ///< J (> 0)
  double P_max = 2.0;        ///< W (> 0)
  bool energy_limit = true;
  bool power_limit = true;
  bool tank = true;
  double tank_initial_energy = 12.0;     ///< J
  double tank_epsilon = 0.5;             ///< J, 0 < ε < initial
  std::optional<double> tank_max_energy;  ///< J (≥ initial) or none
  double period = 1e-3;                  ///< nominal control period, s (tank guard only)

  /// @throws InvalidParameter naming the field.
  void validate() const;
};

/// What one step of OneDofController computed.
struct OneDofTelemetry {
  double kinetic_energy = 0;            ///< T_k = ½ m ẋ²
  double initial_potential_energy = 0;  ///< ½ k0 x_e²
  double potential_energy = 0;          ///< ½ k x_e²
  double total_energy = 0;              ///< T_k + ½ k x_e² (1)
  double stiffness = 0;                 ///< k (2)
  double energy_scale = 1;              ///< k / k0 ∈ [0, 1]
  double damping = 0;                   ///< b (4)
  double damping_scale = 1;             ///< b / b0 ≥ 1
  double controller_power = 0;          ///< P_c = (k x_e − b ẋ) ẋ (3), after scaling
  double tank_energy = 0;               ///< J
  double force_before_tank = 0;         ///< F_c = k x_e − b ẋ (5), N
  double force = 0;                     ///< what is sent, N
  bool energy_limit_active = false;
  bool power_limit_active = false;
  bool tank_depleted = false;           ///< H ≤ ε
  bool tank_guard_active = false;
  bool fault = false;                   ///< non-finite input: zero force, latched until reset
};

/// The 1-DOF controller of the paper (eqs. 1-5) with its energy tank (eqs. 24-26):
///   x_e = x_d − x;  E_tot = ½ m ẋ² + ½ k0 x_e²
///   k = k0 if E_tot ≤ E_max, else clamp((2 E_max − m ẋ²)/x_e², 0, k0)        (2), clamped at 0 (docs/controller.md)
///   b = b0 if P_c(b0) ≤ P_max, else (k x_e ẋ − P_max)/ẋ²                      (4), ≥ b0 when it acts
///   F_c = k x_e − b ẋ;  the tank (law 26, DepletedLaw::decouple) passes F_c while H > ε or F_c ẋ < 0.
/// The tank is charged with the exact port energy H ← H − F(k−1)(x(k) − x(k−1)). step() is noexcept
/// and allocation-free.
class OneDofController {
 public:
  /// @throws InvalidParameter if params.validate() fails.
  explicit OneDofController(const OneDofParams& params);

  /// Desired position x_d, m. Non-finite: the next step faults.
  void set_reference(double x_d) noexcept { reference_ = x_d; }
  double reference() const noexcept { return reference_; }
  /// Starts a run at x: tank to its initial energy, fault cleared.
  void reset(double x) noexcept;
  /// One step; returns the force to send, N.
  double step(double x, double xd) noexcept;
  const OneDofTelemetry& telemetry() const noexcept { return telemetry_; }
  /// @throws InvalidParameter (old parameters kept).
  void set_params(const OneDofParams& params);
  const OneDofParams& params() const noexcept { return params_; }

 private:
  OneDofParams params_;
  EnergyTanks tank_;
  OneDofTelemetry telemetry_;
  double reference_ = 0.0;
  double x_previous_ = 0.0;
  double force_previous_ = 0.0;
  bool has_previous_ = false;
  bool latched_ = false;
};

}  // namespace seaic
