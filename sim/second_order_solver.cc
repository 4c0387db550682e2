// The reduced Newton solve: from x1 − γ x2 = b1 and M21 x1 + M22 x2 = b2 follows
// (M22 + γ M21) x2 = b2 − M21 b1, then x1 = b1 + γ x2. A 6x6 LU instead of CVODE's 12x12.
#include "sim/second_order_solver.h"

#include <sundials/sundials_nvector.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <Eigen/Dense>

#include <new>

namespace boomsim::sim {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Vector12 = Eigen::Matrix<double, 12, 1>;

struct Content {
  double gamma = 0;
  Matrix6 M21 = Matrix6::Zero();
  Eigen::PartialPivLU<Matrix6> lu;
};

Content& content(SUNLinearSolver S) {
  return *static_cast<Content*>(S->content);
}

SUNLinearSolver_Type get_type(SUNLinearSolver) {
  return SUNLINEARSOLVER_DIRECT;
}
SUNLinearSolver_ID get_id(SUNLinearSolver) {
  return SUNLINEARSOLVER_CUSTOM;
}

int setup(SUNLinearSolver S, SUNMatrix A) {
  const Eigen::Map<const Matrix12> M(SUNDenseMatrix_Data(A));
  Content& c = content(S);
  c.gamma = -M(0, 6);
  // A = I − γJ with J's top half [0 I]: anything else means the Jacobian broke the contract.
  if (M(0, 0) != 1.0 || M(0, 1) != 0.0 || M(1, 7) != -c.gamma) return SUNLS_ILL_INPUT;
  c.M21 = M.block<6, 6>(6, 0);
  c.lu.compute(M.block<6, 6>(6, 6) + c.gamma * c.M21);
  // A vanishing pivot (relative to the largest) means singular: CVODE retries with a smaller step.
  const auto pivots = c.lu.matrixLU().diagonal().cwiseAbs();
  if (!(pivots.minCoeff() > 1e-14 * pivots.maxCoeff())) return SUNLS_LUFACT_FAIL;
  return SUNLS_SUCCESS;
}

int solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, sunrealtype) {
  const Content& c = content(S);
  const Eigen::Map<const Vector12> rhs(N_VGetArrayPointer(b));
  Eigen::Map<Vector12> out(N_VGetArrayPointer(x));
  const Eigen::Matrix<double, 6, 1> b1 = rhs.head<6>();
  const Eigen::Matrix<double, 6, 1> x2 = c.lu.solve(rhs.tail<6>() - c.M21 * b1);
  out.head<6>() = b1 + c.gamma * x2;
  out.tail<6>() = x2;
  return SUNLS_SUCCESS;
}

int free_solver(SUNLinearSolver S) {
  delete static_cast<Content*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

SUNLinearSolver make_second_order_solver(SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->content = new (std::nothrow) Content;
  if (!S->content) {
    SUNLinSolFreeEmpty(S);
    return nullptr;
  }
  S->ops->gettype = get_type;
  S->ops->getid = get_id;
  S->ops->setup = setup;
  S->ops->solve = solve;
  S->ops->free = free_solver;
  return S;
}

}  // namespace boomsim::sim
