// seaic: the safety- and energy-aware impedance controller for a mass on a line (paper §III-A, §IV-A).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "seaic/control/energy_tanks.hpp"
#include "seaic/control/safety_layer.hpp"
#include "seaic/control/telemetry.hpp"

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
  double tank_initial_energy = 12.0;      ///< J
  double tank_epsilon = 0.5;              ///< J, 0 < ε < initial
  std::optional<double> tank_max_energy;  ///< J (≥ initial) or none
  double period = 1e-3;                   ///< nominal control period, s (tank guard, sampled-data damping bound)
  double damping_bound = 1.0;             ///< sampled-data bound on b·period/m, (0, 2] (SampledDamping)
  double overdraft_tolerance = 1e-9;      ///< J (≥ 0): a larger tank deficit latches the fault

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
  double damping = 0;                   ///< b applied (4), ≤ damping_bound·m/period
  double damping_scale = 1;             ///< β ≥ 1: the scale of b0 the power limit asked for
  double controller_power = 0;          ///< P_c = (k x_e − b ẋ) ẋ (3), after scaling
  double tank_energy = 0;               ///< J
  double tank_deficit = 0;              ///< energy the tank delivered beyond what it held since reset, J
  double delivered_energy = 0;          ///< Σ F(k−1)·Δx since reset, J
  double force_before_tank = 0;         ///< F_c = k x_e − b ẋ (5), N
  double force = 0;                     ///< what is sent, N
  bool energy_limit_active = false;
  bool power_limit_active = false;
  bool tank_depleted = false;  ///< H ≤ ε
  bool tank_guard_active = false;
  bool damping_capped = false;  ///< the sampled-data bound held b below β b0
  /// the step is in its fault state (zero force): see fault_code; latched until reset except no_reference
  bool fault = false;
  /// why, as the arm's controller names it: no_reference (step before set_reference), nonfinite_state,
  /// nonfinite_reference, invalid_reference (|x_d| > Controller::max_reference_distance), nonfinite_output
  /// (an energy or the force overflowed: e.g. ẋ = 1e200), energy_overdraft
  Fault fault_code = Fault::none;
};

/// The 1-DOF controller of the paper (eqs. 1-5) with its energy tank (eqs. 24-26), on the arm's safety layer
/// and tank core:
///   1. tank: H ← H − F(k−1)(x(k) − x(k−1))  (EnergyTanks::bill, the arm's stage 1: the exact port energy)
///   2. x_e = x_d − x;  T_k = ½ m ẋ²;  V_i = ½ k0 x_e²
///   3. k = λ k0, λ = energy_scale(T_k, V_i, E_max): k0 if T_k + V_i ≤ E_max, else clamp((2 E_max − m ẋ²)/x_e², 0, k0)
///   (2)
///   4. b = β b0 with β from limit_power(): b0 if (k x_e − b0 ẋ) ẋ ≤ P_max, else (k x_e ẋ − P_max)/ẋ² (4),
///      held at damping_bound·m/period (SampledDamping, n = 1); if even that cannot hold P_max, k is scaled too
///   5. F_c = k x_e − b ẋ;  the tank (gate_tank, law 26) passes F_c while H > ε or F_c ẋ < 0.
/// step() is noexcept and allocation-free.
class OneDofController {
 public:
  /// @throws InvalidParameter if params.validate() fails.
  explicit OneDofController(const OneDofParams& params);

  /// Desired position x_d, m. Non-finite or beyond Controller::max_reference_distance: the next step faults.
  void set_reference(double x_d) noexcept {
    reference_ = x_d;
    has_reference_ = true;
  }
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
  double fault_step(Fault why) noexcept;
  void record(double T_k, double V_i, double x_e, double xd, double k, double b, double beta, double F_c, double F,
              const TankGate& gate) noexcept;
  double max_energy() const noexcept;

  OneDofParams params_;
  SampledDamping damping_;
  Eigen::MatrixXd mass_, damping_gain_;  // 1×1: m and b0 for SampledDamping
  Eigen::VectorXd velocity_, force_;     // size 1
  OneDofTelemetry telemetry_;
  EnergyTanks tank_;                               // one tank, billed and capped as the arm's (EnergyTanks::bill)
  Eigen::VectorXd held_force_, dx_, port_energy_;  // size 1: F(k−1), x(k) − x(k−1) and their product for bill()
  double delivered_ = 0.0;
  double reference_ = 0.0;
  double x_previous_ = 0.0;
  double force_previous_ = 0.0;
  bool has_previous_ = false, bill_previous_ = false;
  bool latched_ = false;
  bool has_reference_ = false;
};

}  // namespace seaic
