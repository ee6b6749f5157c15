#include "core/registration/fine_registration.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "core/math/pose.hpp"
#include "core/registration/kdtree.hpp"

namespace twinbench {

namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Source points are processed in fixed blocks whose partial sums are added in block order,
// so every sum (and so the result) is the same for any number of threads.
constexpr int kBlockSize = 256;

// The warm-up stops at this multiple of the tolerances; the full source then converges.
constexpr double kWarmUpToleranceScale = 10.0;
// Below this multiple of the tolerances a plain step that raises the energy ends the loop
// (the polish follows).
constexpr double kNearConvergenceScale = 1000.0;

int NumBlocks(std::size_t n) { return static_cast<int>((n + kBlockSize - 1) / kBlockSize); }

bool NeedsNormals(FineResidual r) { return r != FineResidual::kPointToPoint; }

void CheckSettings(const FineRegistrationSettings& s, const char* what) {
  auto fail = [&](const std::string& field, double value, const char* expected) {
    std::ostringstream os;
    os << what << ": settings." << field << " is " << value << ", expected " << expected;
    throw std::invalid_argument(os.str());
  };
  if (!(s.max_correspondence_distance > 0.0) || !std::isfinite(s.max_correspondence_distance))
    fail("max_correspondence_distance", s.max_correspondence_distance, "a finite value > 0 m");
  if (s.max_iterations < 1) fail("max_iterations", s.max_iterations, ">= 1");
  if (!(s.translation_tolerance >= 0.0))
    fail("translation_tolerance", s.translation_tolerance, ">= 0 m");
  if (!(s.rotation_tolerance >= 0.0)) fail("rotation_tolerance", s.rotation_tolerance, ">= 0 rad");
  if (!(s.gicp_epsilon > 0.0 && s.gicp_epsilon <= 1.0))
    fail("gicp_epsilon", s.gicp_epsilon, "in (0, 1]");
  if (!(s.gicp_robust_scale >= 0.0 && s.gicp_robust_scale <= 1.0))
    fail("gicp_robust_scale", s.gicp_robust_scale, "in [0, 1] m");
  if (s.covariance_neighbors < 3) fail("covariance_neighbors", s.covariance_neighbors, ">= 3");
  if (s.num_threads < 1) fail("num_threads", s.num_threads, ">= 1");
  if (s.anderson_depth < 0) fail("anderson_depth", s.anderson_depth, ">= 0");
  if (s.warm_up_points < 0) fail("warm_up_points", s.warm_up_points, ">= 0");
}

void CheckInputCloud(const PointCloud& cloud, const char* what) {
  if (cloud.empty()) throw std::invalid_argument(std::string(what) + ": the cloud is empty");
  if (cloud.size() < 3) {
    throw std::invalid_argument(std::string(what) + ": the cloud has " +
                                std::to_string(cloud.size()) + " points, expected at least 3");
  }
  CheckCloud(cloud, what);
}

// Surface normals by PCA of the k nearest neighbours (the eigenvector of the smallest
// eigenvalue of their covariance); they define the point-to-plane residual (Eq. 3.5) and
// the GICP covariances R diag(eps, 1, 1) R^T = I - (1 - eps) n n^T (Eq. 3.7).
// The normal of the `count` points index(0), index(1), ... (in that order).
template <class Index>
Eigen::Vector3f PcaNormal(const std::vector<Eigen::Vector3f>& points, int count,
                          const Index& index) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int m = 0; m < count; ++m) {
    const Eigen::Vector3f& p = points[index(m)];
    mean += p.cast<double>();
  }
  mean /= static_cast<double>(count);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int m = 0; m < count; ++m) {
    const Eigen::Vector3f& p = points[index(m)];
    const Eigen::Vector3d d = p.cast<double>() - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  const Eigen::Vector3d normal = eig.eigenvectors().col(0);
  // Coincident neighbours have no plane; any unit vector is as good as another.
  return normal.allFinite() ? Eigen::Vector3f(normal.cast<float>()) : Eigen::Vector3f::UnitZ();
}

// PCA normals of `points` from their k nearest: where `known` (may be null) holds a point's
// k nearest beyond doubt (CloudNeighbors::HoldsNearest) they are taken from it, the same
// points in the same order as the search finds them, so the normals are the same bit for
// bit; the other points are searched (`tree`, built here only when one is needed).
std::vector<Eigen::Vector3f> PcaNormals(const std::vector<Eigen::Vector3f>& points, int k,
                                        int num_threads, const CloudNeighbors* known,
                                        const KdTree* tree = nullptr) {
  const int n = static_cast<int>(points.size());
  std::vector<char> listed(points.size(), 0);
  bool search = false;
  for (int i = 0; i < n; ++i) {
    listed[i] = known && known->HoldsNearest(i, k);
    search = search || !listed[i];
  }
  std::optional<KdTree> own;
  if (search && !tree) tree = &own.emplace(points);
  std::vector<Eigen::Vector3f> normals(points.size());
#pragma omp parallel num_threads(num_threads)
  {
    std::vector<Neighbor> nbrs;
#pragma omp for schedule(static)
    for (int i = 0; i < n; ++i) {
      if (listed[i]) {
        const int* index = known->index.data() + static_cast<std::size_t>(i) * known->stride;
        normals[i] = PcaNormal(points, k, [index](int m) { return index[m]; });
      } else {
        tree->KNearest(points[i], k, nbrs);
        normals[i] = PcaNormal(points, static_cast<int>(nbrs.size()),
                               [&nbrs](int m) { return nbrs[m].index; });
      }
    }
  }
  return normals;
}

// Sums of one block of source points (and of all of them, once reduced).
struct Partial {
  Matrix6d H = Matrix6d::Zero();  // J^T W J
  Vector6d b = Vector6d::Zero();  // J^T W r
  double cost = 0.0;              // sum of the residual's cost r^T W r over inliers
  double sq_distance = 0.0;       // sum of |T s - q|^2 over inliers
  int inliers = 0;

  void Add(const Partial& o) {
    H += o.H;
    b += o.b;
    cost += o.cost;
    sq_distance += o.sq_distance;
    inliers += o.inliers;
  }
};

// A correspondence pass's `linearize` that adds nothing: matches, inliers and squared
// distances only (the fitness, the polish's rematch after an inexact round).
constexpr auto kCountOnly = [](int, int, const Eigen::Vector3d&, const Eigen::Vector3d&, Partial&) {
};

Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return S;
}

// The pluggable residuals. Each linearizes one correspondence (source point i moved to
// p = T s_i, target point j = q, r = p - q) in the increment xi = [w; v]: the source is
// rotated by exp(w) about its current centroid c and then translated by v, so
// p(xi) ~ p + w x (p - c) + v and dp/dxi = [-[l]x, I] with the lever l = p - c.

// Alg. 1: |q - T s|^2.
struct PointToPointResidual {
  static constexpr int kMinInliers = 3;

  void Begin(const Eigen::Isometry3d&) {}
  double OutlierCost(double max_distance) const { return max_distance * max_distance; }
  // J = [-[l]x, I] makes J^T J a function of sum l l^T, sum l and the count alone: those
  // raw moments are summed here (upper triangle and column 3 of H; this runs for every
  // point and pass) and turned into J^T J by Finish.
  void Linearize(int, int, const Eigen::Vector3d& r, const Eigen::Vector3d& l, Partial& acc) const {
    acc.H(0, 0) += l.x() * l.x();
    acc.H(0, 1) += l.x() * l.y();
    acc.H(0, 2) += l.x() * l.z();
    acc.H(1, 1) += l.y() * l.y();
    acc.H(1, 2) += l.y() * l.z();
    acc.H(2, 2) += l.z() * l.z();
    acc.H(0, 3) += l.x();
    acc.H(1, 3) += l.y();
    acc.H(2, 3) += l.z();
    acc.b.head<3>() += l.cross(r);
    acc.b.tail<3>() += r;
    acc.cost += r.squaredNorm();
  }
  static void Finish(Partial& total) {
    Eigen::Matrix3d L = total.H.topLeftCorner<3, 3>().selfadjointView<Eigen::Upper>();
    const Eigen::Vector3d sum_l = total.H.block<3, 1>(0, 3);
    total.H.topLeftCorner<3, 3>() = L.trace() * Eigen::Matrix3d::Identity() - L;
    total.H.topRightCorner<3, 3>() = Skew(sum_l);
    total.H.bottomLeftCorner<3, 3>() = -Skew(sum_l);
    total.H.bottomRightCorner<3, 3>() = total.inliers * Eigen::Matrix3d::Identity();
  }
};

// Eq. 3.5: (n_j . (q_j - T s_i))^2 with target normals n_j.
struct PointToPlaneResidual {
  static constexpr int kMinInliers = 6;
  const std::vector<Eigen::Vector3f>& target_normals;

  void Begin(const Eigen::Isometry3d&) {}
  double OutlierCost(double max_distance) const { return max_distance * max_distance; }
  static void Finish(Partial&) {}
  void Linearize(int, int j, const Eigen::Vector3d& d, const Eigen::Vector3d& lever,
                 Partial& acc) const {
    const Eigen::Vector3d n = target_normals[j].cast<double>();
    const double r = n.dot(d);
    Vector6d J;
    J << lever.cross(n), n;
    acc.H.noalias() += J * J.transpose();
    acc.b.noalias() += J * r;
    acc.cost += r * r;
  }
};

// Eq. 3.6-3.7: d^T (C_Q + R C_P R^T)^-1 d, d = q - T s, C = I - (1 - eps) n n^T; the
// weight is held fixed while linearizing (Gauss-Newton, as Segal's GICP does).
//
// This runs for every inlier of every pass, so it is written out. With a = 1 - eps and the
// unit normals u = n_q, v = R n_p, the combined covariance 2 I - a (u u^T + v v^T) is the
// identity's multiple minus a rank-2 term, and Woodbury's identity inverts it in closed form:
//   W = I / 2 + (alpha (u u^T + v v^T) + beta (u v^T + v u^T)) / 4,
//   g = 1 / a - 1 / 2, c = u . v, det = g^2 - c^2 / 4, alpha = g / det, beta = c / (2 det)
// (det >= eps / a^2 > 0: parallel normals are the worst case). With J = [-[l]x, I],
//   J^T W J = [[-[l]x W [l]x, [l]x W], [-W [l]x, W]],  J^T W r = [l x (W r); W r],
// so only W, [l]x W and the upper triangle of -[l]x W [l]x are summed (Finish mirrors it).
struct GeneralizedResidual {
  static constexpr int kMinInliers = 3;
  const std::vector<Eigen::Vector3f>& target_normals;
  const std::vector<Eigen::Vector3f>& source_normals;
  double epsilon;
  double robust_c2 = 0.0;  // c^2 of the Cauchy loss (0: least squares)
  bool with_cost = true;   // sum the loss (the loop's energy reads it; the polish does not)
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();

  // Weight's constants of epsilon, once per pass (the same values as computed per call).
  bool isotropic = false;
  double g = 0.0, quarter_g = 0.0;

  void Begin(const Eigen::Isometry3d& T) {
    R = T.linear();
    const double a = 1.0 - epsilon;
    isotropic = !(a > 0.0);  // eps = 1
    g = isotropic ? 0.0 : 1.0 / a - 0.5;
    quarter_g = 0.25 * g;
  }
  // The loss of a squared Mahalanobis residual.
  double Loss(double m2) const {
    return robust_c2 > 0.0 ? robust_c2 * std::log1p(m2 / robust_c2) : m2;
  }
  double OutlierCost(double max_distance) const {
    return Loss(max_distance * max_distance / (2.0 * epsilon));
  }
  // The weight W of one correspondence (Woodbury, above), g = 1 / (1 - eps) - 1/2.
  Eigen::Matrix3d Weight(const Eigen::Vector3d& u, const Eigen::Vector3d& v) const {
    if (isotropic) return 0.5 * Eigen::Matrix3d::Identity();
    const double c = u.dot(v);
    const double det = g * g - 0.25 * c * c;
    const double alpha = quarter_g / det, beta = 0.125 * c / det;
    // alpha (u u^T + v v^T) + beta (u v^T + v u^T): symmetric to the last bit (the two sums of
    // an entry and its mirror have the same terms, and addition commutes), so the upper
    // triangle is computed and mirrored.
    Eigen::Matrix3d W;
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i <= j; ++i) {
        W(i, j) = W(j, i) =
            alpha * (u[i] * u[j] + v[i] * v[j]) + beta * (u[i] * v[j] + v[i] * u[j]);
      }
    }
    W.diagonal().array() += 0.5;
    return W;
  }
  void Linearize(int i, int j, const Eigen::Vector3d& r, const Eigen::Vector3d& l,
                 Partial& acc) const {
    const Eigen::Vector3d u = target_normals[j].cast<double>();
    const Eigen::Vector3d v = R * source_normals[i].cast<double>();
    Eigen::Matrix3d W = Weight(u, v);
    Eigen::Vector3d w = W * r;
    const double m2 = r.dot(w);
    if (with_cost) acc.cost += Loss(m2);
    if (robust_c2 > 0.0) {  // reweighted: the loss's derivative at m2
      const double weight = 1.0 / (1.0 + m2 / robust_c2);
      W *= weight;
      w *= weight;
    }
    // A = [l]x W: column k is l x W_k.
    Eigen::Matrix3d A;
    A.col(0) = l.cross(W.col(0));
    A.col(1) = l.cross(W.col(1));
    A.col(2) = l.cross(W.col(2));
    // -[l]x W [l]x = A [l]x^T, its upper triangle: row m of A times the columns of [l]x^T,
    // [[0, lz, -ly], [-lz, 0, lx], [ly, -lx, 0]], without the zero terms (the product's sums
    // in the same order).
    Eigen::Matrix3d M;
    for (int m = 0; m < 3; ++m) {
      M(m, 0) = A(m, 1) * -l.z() + A(m, 2) * l.y();
      M(m, 1) = A(m, 0) * l.z() + A(m, 2) * -l.x();
      M(m, 2) = A(m, 0) * -l.y() + A(m, 1) * l.x();
    }
    for (int m = 0; m < 3; ++m) {
      for (int k = m; k < 3; ++k) {
        acc.H(m, k) += M(m, k);
        acc.H(3 + m, 3 + k) += W(m, k);
      }
    }
    acc.H.topRightCorner<3, 3>() += A;
    acc.b.head<3>() += l.cross(w);
    acc.b.tail<3>() += w;
  }
  // The lower triangle from the upper one (J^T W J is symmetric).
  static void Finish(Partial& total) {
    total.H.triangularView<Eigen::StrictlyLower>() = total.H.transpose();
  }
};

// A source point's match and the search it came from. The search at `at` found the
// `count` nearest target points (the kMatchCandidates nearest, or all within its bound B)
// and every other target point lies at least `reach` from `at` (the last one's distance, or
// B). Once the point has moved by m, every other point lies at least reach - m away, so
// when the nearest of the candidates is nearer than that it is the nearest of all: the pass
// recomputes the candidates' distances and skips the search (an exact early exit, which
// makes the many small steps near convergence cheap, and lasts while the point moves by
// about the spacing of the target's points). A point whose candidates all lie beyond
// d_max while nothing else can come within d_max (reach - m > d_max) stays unmatched
// without a search (the refinement pass's band of silhouette points). A match depends on
// the point's position only, so a later pass of the same source from where this one ended
// starts with them.
constexpr int kMatchCandidates = 4;
struct Match {
  int index = -1;  // the nearest target point (-1: none within d_max)
  int count = -1;  // candidates (-1: search next time)
  float reach = 0.0f;
  Eigen::Vector3f at = Eigen::Vector3f::Zero();
  Eigen::Vector3f q = Eigen::Vector3f::Zero();  // the nearest point (read sequentially)
  std::array<int, kMatchCandidates> candidates;
};

// `add(k, partial, scratch)` for k = 0..n-1 in fixed blocks of kBlockSize, each block's
// sums in its own Partial, reduced in block order: the same sums for any thread count.
// `Scratch` is a per-thread work space.
template <class Scratch, class Add>
Partial BlockedSums(int n, int num_threads, std::vector<Partial>& partials, const Add& add) {
  const int blocks = NumBlocks(static_cast<std::size_t>(n));
  partials.assign(blocks, Partial());
  // A single block runs on one thread.
#pragma omp parallel num_threads(num_threads) if (blocks >= 2)
  {
    Scratch scratch;
#pragma omp for schedule(dynamic, 1)
    for (int blk = 0; blk < blocks; ++blk) {
      Partial acc;  // local, so that the compiler may keep it in registers
      const int end = std::min(n, (blk + 1) * kBlockSize);
      for (int k = blk * kBlockSize; k < end; ++k) add(k, acc, scratch);
      partials[blk] = acc;
    }
  }
  Partial total;
  for (const auto& part : partials) total.Add(part);
  return total;
}

// One correspondence pass: moves every source point by T, finds its nearest target point
// within d_max and lets `linearize(i, j, p, p - q, partial)` add to the block's sums.
// Returns the reduced sums.
template <class Fn>
Partial CorrespondencePass(const std::vector<Eigen::Vector3f>& source, const KdTree& tree,
                           const Eigen::Isometry3d& T, float max_distance, int num_threads,
                           std::vector<Match>& matches, std::vector<Partial>& partials,
                           const Fn& linearize) {
  const auto& target = tree.points();
  const float max_sq_distance = max_distance * max_distance;
  return BlockedSums<std::vector<Neighbor>>(
      static_cast<int>(source.size()), num_threads, partials,
      [&](int i, Partial& acc, std::vector<Neighbor>& nearest) {
        const Eigen::Vector3d p = T * source[i].cast<double>();
        const Eigen::Vector3f pf = p.cast<float>();
        Match& m = matches[i];
        // The nearest candidate, if nothing else can be nearer (float rounding of the
        // distances is far below the 1e-4 kept).
        bool known = false;
        if (m.count >= 0) {
          const float limit = 0.9999f * m.reach - (pf - m.at).norm();
          float best = std::numeric_limits<float>::infinity();
          int best_index = -1;
          for (int k = 0; k < m.count; ++k) {
            const float d2 = (pf - target[m.candidates[k]]).squaredNorm();
            if (d2 < best) best = d2, best_index = m.candidates[k];
          }
          if (limit > 0.0f && best < limit * limit) {
            known = true;
            m.index = best_index;
          } else if (limit > max_distance && !(best <= max_sq_distance)) {
            known = true;  // nothing within d_max
            m.index = -1;
          }
        }
        if (!known) {
          // The search reaches 2 d_max, so that a point found unmatched stays so for d_max
          // without a search.
          const float bound = 2.0f * max_distance;
          tree.KNearest(pf, kMatchCandidates, nearest, bound);
          m.at = pf;
          m.count = static_cast<int>(nearest.size());
          for (int k = 0; k < m.count; ++k) m.candidates[k] = nearest[k].index;
          m.reach = m.count == kMatchCandidates ? std::sqrt(nearest.back().sq_distance) : bound;
          m.index = m.count > 0 ? nearest[0].index : -1;
        }
        if (m.index >= 0) m.q = target[m.index];
        if (m.index < 0 || (pf - m.q).squaredNorm() > max_sq_distance) return;
        const Eigen::Vector3d r(p.x() - m.q.x(), p.y() - m.q.y(), p.z() - m.q.z());
        acc.sq_distance += r.squaredNorm();
        ++acc.inliers;
        linearize(i, m.index, p, r, acc);
      });
}

// The correspondences of the last pass at T: (source index, target index) of every source
// point whose nearest target point lies within d_max (the pairs that pass summed).
std::vector<std::pair<int, int>> Pairs(const std::vector<Eigen::Vector3f>& source,
                                       const Eigen::Isometry3d& T, float max_distance,
                                       const std::vector<Match>& matches) {
  std::vector<std::pair<int, int>> pairs;
  const float max_sq_distance = max_distance * max_distance;
  for (std::size_t i = 0; i < source.size(); ++i) {
    const Match& m = matches[i];
    if (m.index < 0) continue;
    const Eigen::Vector3f pf = (T * source[i].cast<double>()).cast<float>();
    if ((pf - m.q).squaredNorm() > max_sq_distance) continue;
    pairs.emplace_back(static_cast<int>(i), m.index);
  }
  return pairs;
}

// Like CorrespondencePass, on fixed pairs (no search): the sums of `linearize` over them.
template <class Fn>
Partial FixedPass(const std::vector<Eigen::Vector3f>& source,
                  const std::vector<Eigen::Vector3f>& target,
                  const std::vector<std::pair<int, int>>& pairs, const Eigen::Isometry3d& T,
                  int num_threads, std::vector<Partial>& partials, const Fn& linearize) {
  struct None {};
  return BlockedSums<None>(static_cast<int>(pairs.size()), num_threads, partials,
                           [&](int k, Partial& acc, None&) {
                             const auto [i, j] = pairs[k];
                             const Eigen::Vector3d p = T * source[i].cast<double>();
                             const Eigen::Vector3d r = p - target[j].cast<double>();
                             acc.sq_distance += r.squaredNorm();
                             ++acc.inliers;
                             linearize(i, j, p, r, acc);
                           });
}

struct LoopOutcome {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  bool converged = false;
  int iterations = 0;
  Partial last;  // sums of the last accepted iteration's correspondences
  std::string message;
};

// Anderson acceleration of the ICP fixed-point map x -> G(x) (Pavlov et al. 2018, Zhang et
// al. 2021): the next iterate mixes the last `depth` updates. x holds the source centroid's
// position in the target frame and r * log(R_ref^T R), r the source's RMS radius, so both
// halves are in metres. The loop keeps a step only if it lowers the energy.
class Anderson {
 public:
  Anderson(int depth, const Eigen::Vector3d& centroid_source, double radius)
      : depth_(depth), c_(centroid_source), r_(radius) {}

  bool enabled() const { return depth_ > 0; }
  void Reset() { g_.clear(), f_.clear(); }

  // Given the current iterate T and its plain update T_g = G(T), the accelerated iterate
  // (none until there is history: then T_g is next).
  std::optional<Eigen::Isometry3d> Next(const Eigen::Isometry3d& T, const Eigen::Isometry3d& T_g) {
    if (g_.empty()) R_ref_ = T.linear();
    const Vector6d x = ToX(T), g = ToX(T_g);
    if (x.head<3>().norm() > 0.5 * r_) {  // far from the reference rotation: restart
      Reset();
      return std::nullopt;
    }
    g_.push_back(g);
    f_.push_back(g - x);
    if (static_cast<int>(g_.size()) > depth_ + 1) {
      g_.erase(g_.begin());
      f_.erase(f_.begin());
    }
    const int m = static_cast<int>(g_.size()) - 1;
    if (m == 0) return std::nullopt;
    Eigen::Matrix<double, 6, Eigen::Dynamic> dF(6, m), dG(6, m);
    for (int k = 0; k < m; ++k) {
      dF.col(k) = f_[k + 1] - f_[k];
      dG.col(k) = g_[k + 1] - g_[k];
    }
    const Eigen::VectorXd theta = dF.colPivHouseholderQr().solve(f_.back());
    const Vector6d x_next = g - dG * theta;
    if (!x_next.allFinite()) {
      Reset();
      return std::nullopt;
    }
    return FromX(x_next);
  }

 private:
  Vector6d ToX(const Eigen::Isometry3d& T) const {
    Vector6d x;
    x << r_ * RotationLog(R_ref_.transpose() * T.linear()), T * c_;
    return x;
  }
  Eigen::Isometry3d FromX(const Vector6d& x) const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_ref_ * RotationExp(x.head<3>() / r_);
    T.translation() = x.tail<3>() - T.linear() * c_;
    return T;
  }

  int depth_;
  Eigen::Vector3d c_;
  double r_;
  Eigen::Matrix3d R_ref_ = Eigen::Matrix3d::Identity();
  std::vector<Vector6d> g_, f_;
};

// Why the accepted iterate's correspondences cannot give a step: none within the
// correspondence limit, too few for the residual, or not fixing all six degrees of freedom;
// empty when they can.
std::string DegenerateCorrespondences(const Partial& sums, int iter, int min_inliers,
                                      const FineRegistrationSettings& s) {
  std::ostringstream why;
  if (sums.inliers == 0) {
    why << "iteration " << iter << ": no source point has a target point within "
        << "max_correspondence_distance = " << s.max_correspondence_distance << " m";
    return why.str();
  }
  if (sums.inliers < min_inliers) {
    why << "iteration " << iter << ": only " << sums.inliers
        << " correspondences within max_correspondence_distance = " << s.max_correspondence_distance
        << " m; the " << FineResidualName(s.residual) << " residual needs at least " << min_inliers;
    return why.str();
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(sums.H, Eigen::EigenvaluesOnly);
  const double lmax = eig.eigenvalues()(5), lmin = eig.eigenvalues()(0);
  if (!std::isfinite(lmax) || !(lmin > 1e-12 * lmax)) {
    why << "iteration " << iter << ": the " << sums.inliers
        << " correspondences do not constrain all 6 degrees of freedom (normal equations "
        << "eigenvalues " << lmin << " .. " << lmax << ")";
    return why.str();
  }
  return "";
}

// The source's centroid and RMS radius about it (at least 1 um): the frame of Anderson's
// acceleration.
std::pair<Eigen::Vector3d, double> CentroidAndRadius(const std::vector<Eigen::Vector3f>& source) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : source) centroid += p.cast<double>();
  centroid /= static_cast<double>(source.size());
  double sq_radius = 0.0;
  for (const auto& p : source) sq_radius += (p.cast<double>() - centroid).squaredNorm();
  return {centroid, std::max(std::sqrt(sq_radius / source.size()), 1e-6)};
}

// The Gauss-Newton step from an iterate's sums, a rigid motion about its centroid c;
// nullopt when it is not finite. w, v: its rotation vector and shift.
std::optional<Eigen::Isometry3d> GaussNewtonStep(const Partial& sums, const Eigen::Vector3d& c,
                                                 double* angle, double* shift) {
  const Vector6d xi = -sums.H.ldlt().solve(sums.b);
  if (!xi.allFinite()) return std::nullopt;
  const Eigen::Vector3d w = xi.head<3>(), v = xi.tail<3>();
  Eigen::Isometry3d step = Eigen::Isometry3d::Identity();
  step.linear() = RotationExp(w);
  step.translation() = c + v - step.linear() * c;
  *angle = w.norm();
  *shift = v.norm();
  return step;
}

// Alg. 1's loop, shared by all residuals: correspondences, a Gauss-Newton step on the
// residual, explicit convergence test on the step. The energy (the residual's cost with
// nearest-neighbour correspondences) guards the accelerated iterates: one that does not
// lower it is replaced by the plain step. Far from convergence that energy is too rugged to
// judge steps by, and plain steps stand, as in Alg. 1. Near convergence (steps below 1000
// times the tolerances) a plain step that raises it ends the loop; point-to-plane and GICP
// meet that often, because their cost is not what the Euclidean nearest neighbour
// minimizes, so they can fall into a 2-cycle of tiny steps.
//
// The loop's end point is then made exact by Polish: the correspondences held fixed, the
// cost becomes smooth, and Gauss-Newton on it is run to the tolerances; then the points are
// matched again at the new pose, and this repeats until the matches no longer change (or
// kPolishRounds). The end point is a stationary point of the cost with its own nearest-
// neighbour correspondences, not wherever a damped step happened to stop (which left the
// end point up to ~1 um / 2e-5 rad from it on synthetic data and, on stereo clouds, moved
// registrations by tens of um when 1 % of the points were dropped). A round's solve stops
// early, once its step is under kInexactSolve of the previous round's motion: its pairs
// change after it anyway; the last round, and a round whose matches came back unchanged,
// are solved to the tolerances (on the default campaign 1062 -> 513 steps on fixed pairs,
// no registration moved more than 0.009 mm).
constexpr int kPolishRounds = 8;
constexpr int kPolishSteps = 30;
constexpr double kInexactSolve = 0.3;

template <class Residual>
LoopOutcome RunIcp(const std::vector<Eigen::Vector3f>& source, const KdTree& tree,
                   const Eigen::Isometry3d& initial, const FineRegistrationSettings& s,
                   double tolerance_scale, bool polish, Residual residual,
                   std::vector<Match>& matches) {
  const double rotation_tolerance = tolerance_scale * s.rotation_tolerance;
  const double translation_tolerance = tolerance_scale * s.translation_tolerance;
  // Plain variables, not a structured binding: C++17 lambdas cannot capture those.
  const auto centroid_and_radius = CentroidAndRadius(source);
  const Eigen::Vector3d centroid_source = centroid_and_radius.first;
  const double radius = centroid_and_radius.second;
  Anderson anderson(s.anderson_depth, centroid_source, radius);
  const float max_distance = static_cast<float>(s.max_correspondence_distance);
  const double outlier_cost = residual.OutlierCost(s.max_correspondence_distance);
  std::vector<Partial> partials;

  // The sums at T with nearest-neighbour correspondences (updating `matches`).
  auto matched_sums = [&](const Eigen::Isometry3d& T) {
    const Eigen::Vector3d c = T * centroid_source;
    residual.Begin(T);
    Partial sums =
        CorrespondencePass(source, tree, T, max_distance, s.num_threads, matches, partials,
                           [&](int i, int j, const Eigen::Vector3d& p, const Eigen::Vector3d& r,
                               Partial& acc) { residual.Linearize(i, j, r, p - c, acc); });
    Residual::Finish(sums);
    return sums;
  };

  LoopOutcome out;  // out.T: the accepted iterate, out.last: its sums
  out.T = initial;
  enum class Kind { kInitial, kPlain, kAccelerated };
  Kind kind = Kind::kInitial;
  Eigen::Isometry3d T = initial;  // the iterate evaluated next
  double accepted_energy = std::numeric_limits<double>::infinity();
  Eigen::Vector3d c_accepted = Eigen::Vector3d::Zero();
  double last_angle = 0.0, last_shift = 0.0;
  bool ended = false;             // by convergence or by a rising energy near it: polish next
  bool last_is_accepted = false;  // the last pass ran at out.T (its matches are out.T's)
  for (int iter = 1; iter <= s.max_iterations; ++iter) {
    out.iterations = iter;
    const Eigen::Vector3d c = T * centroid_source;
    const Partial sums = matched_sums(T);
    const double energy =
        sums.cost + outlier_cost * static_cast<double>(source.size() - sums.inliers);
    // Keep the iterate if it lowers the energy or came from a long plain step; otherwise
    // fall back to the plain step, or end near convergence.
    const bool long_step = last_angle >= kNearConvergenceScale * s.rotation_tolerance ||
                           last_shift >= kNearConvergenceScale * s.translation_tolerance;
    const bool accept =
        kind == Kind::kInitial || energy < accepted_energy || (kind == Kind::kPlain && long_step);
    last_is_accepted = accept;
    if (accept) {
      out.T = T;
      out.last = sums;
      accepted_energy = energy;
      c_accepted = c;
      out.message = DegenerateCorrespondences(sums, iter, Residual::kMinInliers, s);
      if (!out.message.empty()) return out;
    } else if (kind == Kind::kAccelerated) {
      anderson.Reset();
    } else {
      ended = true;
      break;
    }
    const std::optional<Eigen::Isometry3d> step =
        GaussNewtonStep(out.last, c_accepted, &last_angle, &last_shift);
    if (!step) {
      out.message = "iteration " + std::to_string(iter) + ": the Gauss-Newton step is not finite";
      return out;
    }
    const Eigen::Isometry3d T_plain = *step * out.T;
    // Explicit convergence: the step would move the source by less than both tolerances.
    if (last_angle < rotation_tolerance && last_shift < translation_tolerance) {
      ended = true;
      break;
    }
    const auto T_next = accept && anderson.enabled() ? anderson.Next(out.T, T_plain) : std::nullopt;
    kind = T_next ? Kind::kAccelerated : Kind::kPlain;
    T = T_next ? *T_next : T_plain;
  }
  if (!ended) {
    std::ostringstream why;
    why << "not converged after max_iterations = " << s.max_iterations
        << " iterations: the last step rotated the source by " << last_angle
        << " rad and moved its centroid by " << last_shift << " m (tolerances "
        << rotation_tolerance << " rad, " << translation_tolerance << " m)";
    out.message = why.str();
    return out;
  }

  // Polish (above). The matches must be the accepted iterate's.
  out.converged = true;
  if (!polish) return out;
  if (!last_is_accepted) {
    out.last = matched_sums(out.T);
    ++out.iterations;
  }
  std::vector<std::pair<int, int>> pairs = Pairs(source, out.T, max_distance, matches);
  const auto& target = tree.points();
  // The polish reads no cost, only the Gauss-Newton sums.
  if constexpr (std::is_same_v<Residual, GeneralizedResidual>) residual.with_cost = false;
  // A round's pairs hold until the points are matched again, so its solve need only go
  // kInexactSolve of the way the previous round moved (inexact inner solves); a round
  // whose matches come back unchanged, and the last round, are solved to the tolerances.
  double moved_angle = last_angle, moved_shift = last_shift;  // the main loop's last step
  bool exact = false;
  // Matches and counts at T only: inliers and squared distances, no linearization.
  auto matched_counts = [&](const Eigen::Isometry3d& at) {
    return CorrespondencePass(source, tree, at, max_distance, s.num_threads, matches, partials,
                              kCountOnly);
  };
  bool unchecked = false;  // out.T's matches not yet checked for degeneracy
  struct {
    Eigen::Isometry3d T;
    Partial last;
  } before{out.T, out.last};  // out.T and out.last before the unchecked end point
  for (int round = 0; round < kPolishRounds; ++round) {
    if (round == kPolishRounds - 1) exact = true;
    const double round_rotation_tolerance =
        exact ? rotation_tolerance : std::max(rotation_tolerance, kInexactSolve * moved_angle);
    const double round_translation_tolerance =
        exact ? translation_tolerance
              : std::max(translation_tolerance, kInexactSolve * moved_shift);
    Eigen::Isometry3d Tp = out.T;
    bool settled = false, degenerate = false;
    for (int k = 0; k < kPolishSteps && !settled; ++k) {
      const Eigen::Vector3d c = Tp * centroid_source;
      residual.Begin(Tp);
      Partial sums = FixedPass(source, target, pairs, Tp, s.num_threads, partials,
                               [&](int i, int j, const Eigen::Vector3d& p, const Eigen::Vector3d& r,
                                   Partial& acc) { residual.Linearize(i, j, r, p - c, acc); });
      Residual::Finish(sums);
      ++out.iterations;
      // The first step's sums are those of the round's start with its new pairs: the check
      // the rematch at the end of the last round left to this round (below).
      if (k == 0 && unchecked &&
          !DegenerateCorrespondences(sums, out.iterations, Residual::kMinInliers, s).empty()) {
        degenerate = true;
        break;
      }
      double angle = 0.0, shift = 0.0;
      const std::optional<Eigen::Isometry3d> step = GaussNewtonStep(sums, c, &angle, &shift);
      if (!step) break;
      Tp = *step * Tp;
      settled = angle < round_rotation_tolerance && shift < round_translation_tolerance;
    }
    if (degenerate) {  // the last round's end point had degenerate matches: not taken
      out.T = before.T;
      out.last = before.last;
      break;
    }
    if (!settled || !Tp.matrix().allFinite()) break;  // keep the last settled end point
    // Matched again at the end point. After a round whose solve was inexact another round
    // follows, whose first step sums the new pairs at this very point: that step is the
    // degeneracy check, and the rematch here only counts (no linearization).
    const bool defer = !exact;
    const Partial sums = defer ? matched_counts(Tp) : matched_sums(Tp);
    ++out.iterations;
    if (!defer &&
        !DegenerateCorrespondences(sums, out.iterations, Residual::kMinInliers, s).empty()) {
      break;
    }
    unchecked = defer;
    before = {out.T, out.last};
    moved_angle = RotationLog(Tp.linear() * out.T.linear().transpose()).norm();
    moved_shift = (Tp * centroid_source - out.T * centroid_source).norm();
    out.T = Tp;
    out.last = sums;
    std::vector<std::pair<int, int>> again = Pairs(source, Tp, max_distance, matches);
    if (again == pairs) {
      if (exact) break;
      exact = true;  // the same pairs: solved to the tolerances next round
      continue;
    }
    exact = false;
    pairs = std::move(again);
  }
  out.converged = true;
  return out;
}

// Fitness (RegistrationResult::fitness): mean squared NN distance over the source points
// whose nearest target point lies within max_distance; also returns the count.
std::pair<double, std::size_t> Fitness(const std::vector<Eigen::Vector3f>& source,
                                       const KdTree& tree, const Eigen::Isometry3d& T,
                                       double max_distance, int num_threads,
                                       std::vector<Match>& matches) {
  std::vector<Partial> partials;
  const Partial total = CorrespondencePass(source, tree, T, static_cast<float>(max_distance),
                                           num_threads, matches, partials, kCountOnly);
  if (total.inliers == 0) return {std::numeric_limits<double>::infinity(), 0};
  return {total.sq_distance / total.inliers, static_cast<std::size_t>(total.inliers)};
}

}  // namespace

const char* FineResidualName(FineResidual r) {
  switch (r) {
    case FineResidual::kPointToPoint:
      return "point-to-point";
    case FineResidual::kPointToPlane:
      return "point-to-plane";
    case FineResidual::kGeneralized:
      return "gicp";
  }
  return "?";
}

struct FineRegistrationTarget::Impl {
  Impl(const PointCloud& target, const FineRegistrationSettings& settings)
      : cloud(target), tree(target.points), neighbors(settings.covariance_neighbors) {}

  // PCA normals of the target, computed on first need (thread-safe); returns the time
  // spent here in ms (0 when they were there already).
  double EnsureNormals(int num_threads) const {
    double ms = 0.0;
    std::call_once(normals_once, [&] {
      const auto start = Clock::now();
      normals = PcaNormals(tree.points(), neighbors, num_threads, nullptr, &tree);
      ms = MsSince(start);
    });
    return ms;
  }

  PointCloud cloud;
  KdTree tree;
  int neighbors;
  mutable std::once_flag normals_once;
  mutable std::vector<Eigen::Vector3f> normals;
};

FineRegistrationTarget::FineRegistrationTarget(const PointCloud& target,
                                               const FineRegistrationSettings& settings) {
  CheckSettings(settings, "FineRegistrationTarget");
  CheckInputCloud(target, "FineRegistrationTarget target");
  impl_ = std::make_unique<Impl>(target, settings);
  if (NeedsNormals(settings.residual)) impl_->EnsureNormals(settings.num_threads);
}

FineRegistrationTarget::~FineRegistrationTarget() = default;
FineRegistrationTarget::FineRegistrationTarget(FineRegistrationTarget&&) noexcept = default;
FineRegistrationTarget& FineRegistrationTarget::operator=(FineRegistrationTarget&&) noexcept =
    default;
const PointCloud& FineRegistrationTarget::cloud() const { return impl_->cloud; }

namespace {

// One pass of RegisterFine. `source_normals` are the GICP source covariances' normals:
// computed here when empty (and left for a further pass of the same source); `matches`
// likewise the source points' matches where the pass ended (a further pass starts there).
RegistrationResult FinePass(const PointCloud& source, const FineRegistrationTarget& target,
                            const Eigen::Isometry3d& initial_T_target_source,
                            const FineRegistrationSettings& settings,
                            std::vector<Eigen::Vector3f>& source_normals,
                            std::vector<Match>& matches, bool final_pass = true,
                            const CloudNeighbors* source_neighbors = nullptr) {
  const auto& t = target.impl();
  RegistrationResult result;

  // Surface information the residual needs: target normals (once per target), source
  // normals for the GICP covariances (once per source).
  if (NeedsNormals(settings.residual)) {
    const double ms = t.EnsureNormals(settings.num_threads);
    if (ms > 0.0) result.times.push_back({"normals", ms});
  }
  if (settings.residual == FineResidual::kGeneralized && source_normals.empty()) {
    const auto start = Clock::now();
    source_normals = PcaNormals(source.points, settings.covariance_neighbors, settings.num_threads,
                                source_neighbors);
    result.times.push_back({"covariances", MsSince(start)});
  }

  // The ICP loop with the chosen residual, first on an evenly strided subset of the source
  // (cheap large steps), then on all of it (the answer).
  const auto start = Clock::now();
  auto run = [&](const std::vector<Eigen::Vector3f>& points,
                 const std::vector<Eigen::Vector3f>& normals, const Eigen::Isometry3d& initial,
                 double tolerance_scale, bool polish, std::vector<Match>& m) {
    const auto& s = settings;
    if (m.size() != points.size()) m.assign(points.size(), Match());
    switch (s.residual) {
      case FineResidual::kPointToPoint:
        return RunIcp(points, t.tree, initial, s, tolerance_scale, polish, PointToPointResidual{},
                      m);
      case FineResidual::kPointToPlane:
        return RunIcp(points, t.tree, initial, s, tolerance_scale, polish,
                      PointToPlaneResidual{t.normals}, m);
      case FineResidual::kGeneralized:
        break;
    }
    return RunIcp(
        points, t.tree, initial, s, tolerance_scale, polish,
        GeneralizedResidual{t.normals, normals, s.gicp_epsilon,
                            s.gicp_robust_scale * s.gicp_robust_scale / (2.0 * s.gicp_epsilon)},
        m);
  };
  Eigen::Isometry3d T_start = initial_T_target_source;
  const std::size_t stride = settings.warm_up_points > 0
                                 ? source.size() / static_cast<std::size_t>(settings.warm_up_points)
                                 : 1;
  if (stride >= 2) {
    std::vector<Eigen::Vector3f> points, normals;
    for (std::size_t i = 0; i < source.size(); i += stride) {
      points.push_back(source.points[i]);
      if (!source_normals.empty()) normals.push_back(source_normals[i]);
    }
    std::vector<Match> warm_matches;
    const LoopOutcome warm =
        run(points, normals, T_start, kWarmUpToleranceScale, false, warm_matches);
    if (warm.converged) T_start = warm.T;
  }
  // A pass that only brings the source within a further pass's reach stops at the warm-up's
  // tolerances, unpolished.
  const LoopOutcome out = run(source.points, source_normals, T_start,
                              final_pass ? 1.0 : kWarmUpToleranceScale, final_pass, matches);
  const auto [fitness, fitness_count] =
      Fitness(source.points, t.tree, out.T, settings.max_correspondence_distance,
              settings.num_threads, matches);
  result.times.push_back({"icp", MsSince(start)});

  result.T_target_source = out.T;
  result.converged = out.converged;
  result.iterations = out.iterations;
  result.fitness = fitness;
  result.num_inliers = static_cast<std::size_t>(out.last.inliers);
  if (out.last.inliers > 0) result.inlier_rmse = std::sqrt(out.last.sq_distance / out.last.inliers);
  result.message = out.message;
  if (result.converged && fitness_count == 0) {
    result.converged = false;
    result.message =
        "after the last step no source point has a target point within "
        "max_correspondence_distance";
  }
  return result;
}

void CheckFineInputs(const PointCloud& source, const Eigen::Isometry3d& initial,
                     const FineRegistrationSettings& settings, const char* what) {
  CheckSettings(settings, what);
  CheckInputCloud(source, (std::string(what) + " source").c_str());
  if (!initial.matrix().allFinite()) {
    throw std::invalid_argument(std::string(what) + ": initial_T_target_source is not finite");
  }
}

}  // namespace

RegistrationResult RegisterFine(const PointCloud& source, const FineRegistrationTarget& target,
                                const Eigen::Isometry3d& initial_T_target_source,
                                const FineRegistrationSettings& settings) {
  CheckFineInputs(source, initial_T_target_source, settings, "RegisterFine");
  std::vector<Eigen::Vector3f> source_normals;
  std::vector<Match> matches;
  return FinePass(source, target, initial_T_target_source, settings, source_normals, matches);
}

RegistrationResult RegisterFineAndRefine(const PointCloud& source,
                                         const FineRegistrationTarget& target,
                                         const Eigen::Isometry3d& initial_T_target_source,
                                         const FineRegistrationSettings& settings,
                                         const CloudNeighbors* source_neighbors) {
  CheckFineInputs(source, initial_T_target_source, settings, "RegisterFineAndRefine");
  if (source_neighbors && !source_neighbors->empty()) {
    const CloudNeighbors& nb = *source_neighbors;
    const std::size_t cells = source.size() * static_cast<std::size_t>(std::max(nb.stride, 0));
    if (nb.size() != source.size() || nb.stride < 1 || nb.index.size() != cells ||
        nb.sq_distance.size() != cells || nb.bound.size() != source.size()) {
      throw std::invalid_argument("RegisterFineAndRefine: source_neighbors hold " +
                                  std::to_string(nb.size()) + " points (stride " +
                                  std::to_string(nb.stride) + "), the source " +
                                  std::to_string(source.size()));
    }
  } else {
    source_neighbors = nullptr;
  }
  std::vector<Eigen::Vector3f> source_normals;
  std::vector<Match> matches;
  // With a refinement pass to follow, the first pass only has to bring the source within
  // its reach.
  const bool refine = settings.refine_distance > 0.0;
  RegistrationResult fine =
      FinePass(source, target, initial_T_target_source, settings, source_normals, matches,
               /*final_pass=*/!refine, source_neighbors);
  if (refine && fine.T_target_source.matrix().allFinite()) {
    FineRegistrationSettings second = settings;
    second.max_correspondence_distance = settings.refine_distance;
    second.warm_up_points = 0;
    // The same source: its covariances and matches are the first pass's.
    RegistrationResult refined =
        FinePass(source, target, fine.T_target_source, second, source_normals, matches);
    if (refined.T_target_source.matrix().allFinite() && std::isfinite(refined.fitness)) {
      refined.iterations += fine.iterations;
      refined.times.insert(refined.times.begin(), fine.times.begin(), fine.times.end());
      return refined;
    }
    // Nothing to pair within refine_distance: the first pass, which stopped at the warm-up's
    // tolerances unpolished, is finished as a final pass from where it stopped, and the
    // result says why.
    FineRegistrationSettings finish = settings;
    finish.warm_up_points = 0;
    // Searched afresh: a point the refinement found unmatched within its small reach may
    // have a match within the first pass's.
    matches.clear();
    RegistrationResult finished =
        FinePass(source, target, fine.T_target_source, finish, source_normals, matches);
    finished.iterations += fine.iterations + refined.iterations;
    finished.times.insert(finished.times.begin(), refined.times.begin(), refined.times.end());
    finished.times.insert(finished.times.begin(), fine.times.begin(), fine.times.end());
    const std::string why = "the refinement pass (pairs within refine_distance = " +
                            std::to_string(settings.refine_distance) + " m) found no fit (" +
                            (refined.message.empty() ? "no finite fitness" : refined.message) +
                            "): the first pass's result, finished";
    finished.message = finished.message.empty() ? why : why + "; " + finished.message;
    return finished;
  }
  return fine;
}

RegistrationResult RegisterFine(const PointCloud& source, const PointCloud& target,
                                const Eigen::Isometry3d& initial_T_target_source,
                                const FineRegistrationSettings& settings) {
  CheckSettings(settings, "RegisterFine");
  CheckInputCloud(source, "RegisterFine source");
  const auto start = Clock::now();
  const FineRegistrationTarget prepared(target, settings);
  const double prepare_ms = MsSince(start);
  RegistrationResult result = RegisterFine(source, prepared, initial_T_target_source, settings);
  result.times.insert(result.times.begin(), StageTime{"prepare-target", prepare_ms});
  return result;
}

double FitnessScore(const PointCloud& source, const FineRegistrationTarget& target,
                    const Eigen::Isometry3d& T_target_source, double max_distance) {
  CheckInputCloud(source, "FitnessScore source");
  if (!(max_distance > 0.0)) {
    throw std::invalid_argument("FitnessScore: max_distance is " + std::to_string(max_distance) +
                                ", expected > 0 m");
  }
  std::vector<Match> matches(source.size());
  return Fitness(source.points, target.impl().tree, T_target_source, max_distance, 1, matches)
      .first;
}

}  // namespace twinbench
