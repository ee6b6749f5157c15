#pragma once
// Nearest neighbours in descriptor space (SAC-IA step 2, Sec. 3.1.2; the feature
// evaluation's matching, Sec. 3.1): exact, by brute force over cache-sized blocks. Exact
// squared differences (no |a|^2 + |b|^2 - 2ab cancellation), ties to the lower index,
// each query independent: the same answer for any thread count. Private to twinbench_core.

#include <Eigen/Core>
#include <vector>

namespace twinbench {

/// For each column of `queries` (dim x nq), the indices of its min(k, nr) nearest columns
/// of `references` (dim x nr) in ascending squared Euclidean distance: row-major, nq rows of
/// min(k, nr). Both matrices must have the same number of rows and finite entries.
std::vector<int> KNearestDescriptors(const Eigen::MatrixXf& queries,
                                     const Eigen::MatrixXf& references, int k, int num_threads);

}  // namespace twinbench
