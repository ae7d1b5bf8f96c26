#include "seaic/model/reflected_mass.hpp"

#include "detail/small_dense.hpp"

namespace seaic {

ReflectedMass::ReflectedMass(int dof) : llt_(dof), x_(Eigen::VectorXd::Zero(dof)), y_(Eigen::VectorXd::Zero(dof)) {}

double ReflectedMass::along(const Eigen::Ref<const Eigen::MatrixXd>& M, const Eigen::Ref<const Eigen::MatrixXd>& J_v,
                            const Eigen::Vector3d& u) noexcept {
  llt_.compute(M);
  if (llt_.info() != Eigen::Success) return 0.0;
  x_.noalias() = J_v.transpose() * u;
  llt_.matrixL().solveInPlace(x_);  // L⁻¹ J_vᵀ u: its squared norm is uᵀ J_v M⁻¹ J_vᵀ u
  return from_inverse(x_.squaredNorm());
}

double ReflectedMass::along_factored(const Eigen::Ref<const Eigen::MatrixXd>& lower_inverse,
                                     const Eigen::Ref<const Eigen::MatrixXd>& J_v, const Eigen::Vector3d& u) noexcept {
  const Eigen::Index n = y_.size();
  if (lower_inverse.rows() != n || lower_inverse.cols() != n || J_v.rows() != 3 || J_v.cols() != n) return 0.0;
  dense::with_dof(n, [&](auto size) {
    constexpr int N = decltype(size)::value;
    dense::transpose_product<3, N>(J_v.data(), J_v.outerStride(), n, u.data(), y_.data());
    dense::lower_product<N>(lower_inverse.data(), lower_inverse.outerStride(), n, y_.data(), x_.data());
  });
  return from_inverse(x_.squaredNorm());
}

}  // namespace seaic
