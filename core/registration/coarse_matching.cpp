#include "core/registration/coarse_matching.hpp"

#include <algorithm>
#include <limits>

namespace twinbench {

std::vector<int> KNearestDescriptors(const Eigen::MatrixXf& queries,
                                     const Eigen::MatrixXf& references, int k, int num_threads) {
  const Eigen::Index nq = queries.cols(), nr = references.cols();
  const int kk = static_cast<int>(std::min<Eigen::Index>(std::max(k, 0), nr));
  std::vector<int> out(static_cast<std::size_t>(nq) * kk, -1);
  if (kk == 0 || nq == 0) return out;

  // Blocks of queries against blocks of references, so that both stay in cache.
  constexpr Eigen::Index kQueryBlock = 16;
  const Eigen::Index ref_block = std::max<Eigen::Index>(
      16, (256 * 1024) / (sizeof(float) * std::max<Eigen::Index>(1, references.rows())));
  const Eigen::Index num_blocks = (nq + kQueryBlock - 1) / kQueryBlock;

#pragma omp parallel for schedule(dynamic, 1) num_threads(num_threads)
  for (Eigen::Index b = 0; b < num_blocks; ++b) {
    const Eigen::Index q0 = b * kQueryBlock, q1 = std::min(nq, q0 + kQueryBlock);
    // Per query a sorted list of the best kk (distance, index).
    std::vector<float> best_d((q1 - q0) * kk, std::numeric_limits<float>::infinity());
    std::vector<int> best_i((q1 - q0) * kk, -1);
    for (Eigen::Index r0 = 0; r0 < nr; r0 += ref_block) {
      const Eigen::Index r1 = std::min(nr, r0 + ref_block);
      for (Eigen::Index q = q0; q < q1; ++q) {
        float* d = &best_d[(q - q0) * kk];
        int* idx = &best_i[(q - q0) * kk];
        const auto query = queries.col(q);
        for (Eigen::Index r = r0; r < r1; ++r) {
          const float d2 = (references.col(r) - query).squaredNorm();
          if (!(d2 < d[kk - 1])) continue;  // ties keep the earlier (lower) index
          int j = kk - 1;
          while (j > 0 && d[j - 1] > d2) {
            d[j] = d[j - 1];
            idx[j] = idx[j - 1];
            --j;
          }
          d[j] = d2;
          idx[j] = static_cast<int>(r);
        }
      }
    }
    std::copy(best_i.begin(), best_i.end(), out.begin() + q0 * kk);
  }
  return out;
}

}  // namespace twinbench
