// Explicit instantiations of the QP tests' own solvers (qp_family_solvers.hpp, decision 146):
// compiled once, with the test sources' flags (TUBEWALK_TEST_OPT_FLAGS), for test_qp.cpp and
// test_qp_ipopt.cpp.
#include "qp_family_solvers.hpp"

namespace tubewalk::runtime {
template class QpSolver<double, 6, 2, 6, 20, 8>;
template class QpSolver<float, 6, 2, 6, 20, 8>;
template class QpSolver<double, 6, 2, 6, 20, 8, true>;
template class QpSolver<float, 6, 2, 6, 20, 8, true>;
template class QpSolver<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;
}  // namespace tubewalk::runtime
