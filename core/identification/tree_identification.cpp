#include "core/identification/tree_identification.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core/math/pose.hpp"

namespace twinbench {
namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// The residual of every block at x, as 6-vectors (a point's rotation part 0).
std::vector<Vector6> BlockResiduals(const TreeMeasurementModel& model, const Eigen::VectorXd& x,
                                    const std::vector<int>& blocks) {
  std::vector<int> offset(blocks.size());
  for (std::size_t i = 0; i < blocks.size(); ++i) offset[i] = static_cast<int>(6 * i);
  std::vector<double> raw(6 * blocks.size(), 0.0);
  model.Residuals(x, blocks, offset, raw.data());
  std::vector<Vector6> out(blocks.size());
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    out[i].setZero();
    const int d = model.ChannelSize(model.Blocks()[blocks[i]].channel);
    for (int k = 0; k < d; ++k) out[i][k] = raw[6 * i + k];
  }
  return out;
}

ResidualSummary Summarise(const std::vector<Vector6>& r, const std::vector<bool>& pose,
                          const std::vector<int>& frame_of, int only_frame) {
  ResidualSummary s;
  double sq_t = 0.0, sq_r = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (only_frame >= 0 && frame_of[i] != only_frame) continue;
    const double t = r[i].head<3>().norm();
    ++s.count;
    s.mean_t += t;
    s.max_t = std::max(s.max_t, t);
    sq_t += t * t;
    if (pose[frame_of[i]]) {
      const double a = r[i].tail<3>().norm();
      ++s.rotation_count;
      s.mean_r += a;
      s.max_r = std::max(s.max_r, a);
      sq_r += a * a;
    }
  }
  if (s.count) s.mean_t /= s.count, s.rms_t = std::sqrt(sq_t / s.count);
  if (s.rotation_count) {
    s.mean_r /= s.rotation_count, s.rms_r = std::sqrt(sq_r / s.rotation_count);
  }
  return s;
}

void SummariseAll(const std::vector<Vector6>& r, const TreeProblem& problem,
                  const std::vector<int>& frame_of, ResidualSummary& all,
                  std::vector<ResidualSummary>& per_frame) {
  std::vector<bool> pose;
  for (const MeasuredFrame& f : problem.frames) pose.push_back(f.pose);
  all = Summarise(r, pose, frame_of, -1);
  per_frame.clear();
  for (std::size_t f = 0; f < problem.frames.size(); ++f) {
    per_frame.push_back(Summarise(r, pose, frame_of, static_cast<int>(f)));
  }
}

std::vector<TreeEstimate> Estimates(const TreeMeasurementModel& model, const LeastSquaresFit& fit) {
  const std::vector<TreeParameter>& params = model.parameters();
  std::vector<TreeEstimate> out;
  for (std::size_t k = 0; k < params.size(); ++k) {
    TreeEstimate e;
    e.parameter = params[k];
    e.identifiable = fit.identifiable[k];
    e.value = fit.x[k];
    e.standard_error = fit.standard_error[k];
    for (int c : fit.coupled[k]) e.coupled_with.push_back(params[c].name);
    out.push_back(std::move(e));
  }
  return out;
}

// The rung's fit on all samples; its residuals per block.
void FitRung(const TreeMeasurementModel& model, const TreeProblem& problem,
             const TreeIdentificationSettings& o, RungResult& rung, std::vector<int>& frame_of) {
  const auto start = std::chrono::steady_clock::now();
  const LeastSquaresFit fit = FitResidualModel(model, o);
  rung.parameters = Estimates(model, fit);
  rung.x = fit.x;
  rung.rank = fit.rank;
  rung.condition_number = fit.condition_number;
  rung.iterations = fit.iterations;
  rung.converged = fit.converged;
  rung.outliers = fit.outliers;
  rung.channels = fit.channels;
  rung.base = model.Base(fit.x);
  rung.frame_offsets.clear();
  for (std::size_t f = 0; f < problem.frames.size(); ++f) {
    rung.frame_offsets.push_back(model.FrameOffset(static_cast<int>(f), fit.x));
  }
  const std::vector<ResidualModel::Block>& blocks = model.Blocks();
  std::vector<int> all(blocks.size());
  frame_of.resize(blocks.size());
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    all[b] = static_cast<int>(b);
    frame_of[b] = blocks[b].channel;
  }
  const std::vector<Vector6> r = BlockResiduals(model, fit.x, all);
  rung.residuals.resize(blocks.size());
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    rung.residuals[b].sample = blocks[b].sample;
    rung.residuals[b].frame = blocks[b].channel;
    rung.residuals[b].fit = r[b];
  }
  SummariseAll(r, problem, frame_of, rung.fit, rung.fit_frames);
  rung.seconds_fit = Seconds(start);
}

// k-fold cross-validation: every block's residual at the fit without its sample's fold.
void CrossValidate(const TreeMeasurementModel& model, const TreeProblem& problem,
                   const TreeIdentificationSettings& o, const std::vector<int>& frame_of,
                   RungResult& rung, const std::function<void(const std::string&)>& stage) {
  const auto start = std::chrono::steady_clock::now();
  const int S = model.NumSamples();
  const std::vector<std::vector<int>> folds = CrossValidationFolds(S, o.folds, o.seed);
  std::vector<int> fold_of(S, 0);
  for (std::size_t k = 0; k < folds.size(); ++k) {
    for (int s : folds[k]) fold_of[s] = static_cast<int>(k);
  }
  const std::vector<ResidualModel::Block>& blocks = model.Blocks();
  std::vector<std::vector<int>> held(folds.size());
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    held[fold_of[blocks[b].sample]].push_back(static_cast<int>(b));
  }
  std::vector<std::vector<Vector6>> fold_residuals(folds.size());
  std::string failure;
  const int K = static_cast<int>(folds.size());
#pragma omp parallel for schedule(dynamic) num_threads(std::max(1, o.threads))
  for (int k = 0; k < K; ++k) {
    std::vector<int> train;
    for (int s = 0; s < S; ++s) {
      if (fold_of[s] != k) train.push_back(s);
    }
    try {
      const LeastSquaresFit fit = FitResidualModel(model, o, train);
      fold_residuals[k] = BlockResiduals(model, fit.x, held[k]);
    } catch (const std::exception& e) {
#pragma omp critical
      if (failure.empty()) failure = "fold " + std::to_string(k + 1) + ": " + e.what();
    }
    if (stage) {
#pragma omp critical
      stage("fold " + std::to_string(k + 1) + "/" + std::to_string(K));
    }
  }
  if (!failure.empty()) throw std::invalid_argument("cross-validation " + failure);
  std::vector<Vector6> r(blocks.size(), Vector6::Zero());
  for (std::size_t k = 0; k < folds.size(); ++k) {
    for (std::size_t i = 0; i < held[k].size(); ++i) r[held[k][i]] = fold_residuals[k][i];
  }
  for (std::size_t b = 0; b < blocks.size(); ++b) rung.residuals[b].held_out = r[b];
  SummariseAll(r, problem, frame_of, rung.cv, rung.cv_frames);
  rung.cross_validated = true;
  rung.seconds_cv = Seconds(start);
}

}  // namespace

std::vector<std::vector<int>> CrossValidationFolds(int samples, int folds, unsigned seed) {
  std::vector<int> order(samples);
  for (int s = 0; s < samples; ++s) order[s] = s;
  // Fisher-Yates on mt19937's own output (the standard library's shuffle and distributions
  // differ between implementations; the folds must not).
  std::mt19937 rng(seed);
  for (int i = samples - 1; i > 0; --i) {
    const int j = static_cast<int>(rng() % static_cast<unsigned>(i + 1));
    std::swap(order[i], order[j]);
  }
  std::vector<std::vector<int>> out(std::max(1, folds));
  for (int i = 0; i < samples; ++i) out[i % out.size()].push_back(order[i]);
  for (std::vector<int>& f : out) std::sort(f.begin(), f.end());
  return out;
}

TreeIdentification IdentifyTree(const TreeProblem& problem, const TreeIdentificationSettings& o,
                                const LadderProgress& progress) {
  if (o.ladder.empty()) throw std::invalid_argument("the ladder has no rung");
  TreeIdentification out;
  out.samples = static_cast<int>(problem.samples.size());
  std::vector<GroupSelection> groups;
  for (std::size_t i = 0; i < o.ladder.size(); ++i) {
    const LadderRung& step = o.ladder[i];
    if (step.add.empty()) {
      throw std::invalid_argument("rung '" + step.name + "' adds no parameter group");
    }
    groups.insert(groups.end(), step.add.begin(), step.add.end());
    RungResult rung;
    rung.name = step.name;
    rung.groups = groups;
    std::vector<TreeParameter> params;
    try {
      params = TreeParameters(problem, groups, o.priors);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("rung '" + step.name + "': " + e.what());
    }
    const TreeMeasurementModel model(problem, std::move(params));
    out.blocks = static_cast<int>(model.Blocks().size());
    const int ri = static_cast<int>(i);
    if (progress) progress(ri, "fit");
    std::vector<int> frame_of;
    try {
      FitRung(model, problem, o, rung, frame_of);
      if (o.folds >= 2) {
        CrossValidate(model, problem, o, frame_of, rung, [&](const std::string& stage) {
          if (progress) progress(ri, stage);
        });
      }
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("rung '" + step.name + "': " + e.what());
    }
    out.rungs.push_back(std::move(rung));
  }
  return out;
}

Eigen::VectorXd RungCompliance(const TreeProblem& problem, const RungResult& rung) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(problem.tree->NumVariables());
  for (const TreeEstimate& e : rung.parameters) {
    if (e.parameter.group == TreeGroup::kCompliance) {
      c[*problem.tree->VariableOf(e.parameter.joint)] += e.value;
    }
  }
  return c;
}

KinematicTree CalibratedTree(const TreeProblem& problem, const RungResult& rung,
                             const std::vector<std::string>& frame_links) {
  const KinematicTree& tree = *problem.tree;
  std::vector<TreeParameter> params;
  for (const TreeEstimate& e : rung.parameters) params.push_back(e.parameter);
  const TreeMeasurementModel model(problem, params);
  const std::vector<Eigen::Isometry3d> origins = model.Origins(rung.x);
  std::vector<TreeJoint> joints = tree.joints();
  for (std::size_t j = 0; j < joints.size(); ++j) joints[j].origin = origins[j];
  for (const TreeEstimate& e : rung.parameters) {
    if (e.parameter.group != TreeGroup::kJointOffsets) continue;
    TreeJoint& j = joints[e.parameter.joint];
    j.origin = j.origin * tree.Motion(e.parameter.joint, e.value);
  }
  std::vector<TreeLink> links = tree.links();
  if (frame_links.size() != problem.frames.size()) {
    throw std::invalid_argument(std::to_string(frame_links.size()) + " frame link names for " +
                                std::to_string(problem.frames.size()) + " frames");
  }
  for (std::size_t f = 0; f < problem.frames.size(); ++f) {
    if (tree.FindLink(frame_links[f])) {
      throw std::invalid_argument("the URDF has a link '" + frame_links[f] +
                                  "' already: the measured frame '" + problem.frames[f].name +
                                  "' needs another name");
    }
    TreeLink link;
    link.name = frame_links[f];
    links.push_back(link);
    TreeJoint joint;
    joint.name = frame_links[f] + "_joint";
    joint.type = JointType::kFixed;
    joint.parent = tree.links()[problem.frames[f].link].name;
    joint.child = frame_links[f];
    joint.origin = rung.frame_offsets[f];
    if (!problem.frames[f].pose) joint.origin.linear().setIdentity();
    joints.push_back(joint);
  }
  return KinematicTree(std::move(links), std::move(joints));
}

}  // namespace twinbench
