// A CVODE linear solver for second-order systems y = [x1; x2], ẏ = [x2; a(t, x1, x2)]: the Newton
// matrix I − γJ has J = [[0, I], [J21, J22]], so the 12x12 system reduces to a 6x6 one.
#pragma once

#include <sundials/sundials_linearsolver.h>

namespace boomsim::sim {

// Requires Jacobians whose top half is exactly [0 I] (see closed_loop_jacobian). Free it with
// SUNLinSolFree. Returns nullptr if it cannot be allocated.
SUNLinearSolver make_second_order_solver(SUNContext ctx);

}  // namespace boomsim::sim
