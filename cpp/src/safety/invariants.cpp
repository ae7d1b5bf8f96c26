#include "seaic/safety/invariants.hpp"

namespace seaic::invariants {

double tank_ledger_error(TankPolicy policy, bool capped, const Eigen::Ref<const Eigen::VectorXd>& tank_energy,
                         const Eigen::Ref<const Eigen::VectorXd>& ledger,
                         const Eigen::Ref<const Eigen::VectorXd>& refilled, double stored_total, double initial_total,
                         double delivered, double discarded_total) noexcept {
  const Eigen::Index n = tank_energy.size();
  if (n == 0 || ledger.size() != n || refilled.size() != n) return std::numeric_limits<double>::quiet_NaN();
  if (policy != TankPolicy::budgeted) return (tank_energy - ledger).cwiseAbs().maxCoeff();
  if (!capped) return (tank_energy - ledger - refilled).cwiseAbs().maxCoeff();
  return tank_balance_error(stored_total, initial_total, delivered, discarded_total, 0.0, refilled.sum());
}

}  // namespace seaic::invariants
