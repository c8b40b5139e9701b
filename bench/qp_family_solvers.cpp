// Explicit instantiations of the drone QP family's solvers (qp_family_solvers.hpp); the QP tests'
// own solvers are in qp_test_solvers.cpp.
#include "qp_family_solvers.hpp"

namespace tubewalk::runtime {
template class QpSolver<double, 6, 2, 6, 20, 1>;
template class QpSolver<float, 6, 2, 6, 20, 1>;
#if !TUBEWALK_QP_FAMILY_SMALL
template class QpSolver<double, 6, 2, 10, 20, 1>;
template class QpSolver<double, 6, 2, 20, 20, 1>;
template class QpSolver<float, 6, 2, 10, 20, 1>;
template class QpSolver<float, 6, 2, 20, 20, 1>;
#endif
}  // namespace tubewalk::runtime
