#pragma once
// Internal to plugins/sfm's .cc files (it includes Ceres, which stays out
// of the plugin's public headers): the solver set-up that bundle
// adjustment and the pose graph share.

#include <ceres/ceres.h>

namespace rir::sfm::internal {

// Levenberg-Marquardt on sparse normal equations (SuiteSparse Cholesky;
// dense QR when Ceres was built without it), stopping at a relative cost
// change of 1e-8.
inline ceres::Solver::Options SparseSolverOptions(int max_iterations,
                                                  int num_threads) {
  ceres::Solver::Options o;
  o.max_num_iterations = max_iterations;
  o.num_threads = num_threads;
  o.linear_solver_type =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE)
          ? ceres::SPARSE_NORMAL_CHOLESKY
          : ceres::DENSE_QR;
  o.function_tolerance = 1e-8;
  return o;
}

}  // namespace rir::sfm::internal
