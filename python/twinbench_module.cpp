// The Python module `twinbench`: a thin front end over the same engine the command line
// calls (tools/engine, tools/commands.hpp, tools/file_commands.hpp). Scenarios, campaigns
// (all poses, or any subset in memory), their typed records and evaluation, two point
// clouds registered by any method, and the identification ladder on a URDF and a
// measurement log. Poses are 4 x 4 numpy arrays; clouds N x 3. The engine's calls release
// the GIL; bad input raises twinbench.InputError (a ValueError) naming the file and key.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/measurement_log.hpp"
#include "sim/scenario.hpp"
#include "sim/urdf_tree.hpp"
#include "tools/cloud_io.hpp"
#include "tools/commands.hpp"
#include "tools/engine/campaign_engine.hpp"
#include "tools/engine/dataset.hpp"
#include "tools/engine/identify_engine.hpp"
#include "tools/engine/json_reader.hpp"
#include "tools/engine/pose_log.hpp"
#include "tools/engine/schema.hpp"
#include "tools/file_commands.hpp"
#include "tools/identify_commands.hpp"
#include "tools/identify_output.hpp"

namespace py = pybind11;
using namespace twinbench;

namespace {

// JSON (the records' own schema) as Python objects, through the json module: the dicts a
// user gets are exactly the lines twinbench writes.
py::object ToPython(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

Eigen::Matrix4d Matrix(const Eigen::Isometry3d& T) { return T.matrix(); }

// An N x 3 array (any real dtype) as the bench's cloud.
PointCloud CloudFromArray(const py::array& a, const char* what) {
  const auto points = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!points || points.ndim() != 2 || points.shape(1) != 3) {
    throw py::value_error(std::string(what) + ": expected an N x 3 array of points (m)");
  }
  PointCloud cloud;
  const auto r = points.unchecked<2>();
  cloud.points.reserve(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    const Eigen::Vector3f p(static_cast<float>(r(i, 0)), static_cast<float>(r(i, 1)),
                            static_cast<float>(r(i, 2)));
    if (!p.allFinite()) {
      throw py::value_error(std::string(what) + ": point " + std::to_string(i) + " is not finite");
    }
    cloud.points.push_back(p);
  }
  return cloud;
}

py::array_t<float> ArrayFromCloud(const PointCloud& cloud) {
  py::array_t<float> a({static_cast<py::ssize_t>(cloud.size()), py::ssize_t{3}});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = cloud.points[i][k];
  }
  return a;
}

// A 4 x 4 rigid guess (numpy) as the 16 row-major numbers the register verb's --init takes;
// None: identity.
std::vector<double> GuessNumbers(const py::object& init) {
  if (init.is_none()) return {};
  const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(init);
  if (!m) throw py::value_error("init: expected a 4 x 4 array or 6 numbers");
  if (m.ndim() == 2 && m.shape(0) == 4 && m.shape(1) == 4) {
    return std::vector<double>(m.data(), m.data() + 16);
  }
  if (m.ndim() == 1 && m.shape(0) == 6) return std::vector<double>(m.data(), m.data() + 6);
  throw py::value_error(
      "init: expected a 4 x 4 rigid transform or 6 numbers (x y z in m, roll pitch yaw in deg)");
}

// A method by its name (fk-icp, sift, ...); InputError naming the known ones.
RegistrationMethod MethodFromName(const std::string& name) {
  if (const std::optional<RegistrationMethod> m = ParseMethod(name)) return *m;
  std::string known;
  for (RegistrationMethod k : AllMethods()) {
    known += std::string(known.empty() ? "" : ", ") + MethodName(k);
  }
  throw InputError("method " + name + ": expected one of " + known);
}

std::vector<RegistrationMethod> MethodsFromNames(const std::vector<std::string>& names) {
  std::vector<RegistrationMethod> methods;
  for (const std::string& n : names) methods.push_back(MethodFromName(n));
  return methods;
}

std::vector<std::string> MethodNames(const std::vector<RegistrationMethod>& methods) {
  std::vector<std::string> names;
  for (RegistrationMethod m : methods) names.emplace_back(MethodName(m));
  return names;
}

// A campaign prepared once (its target, tracker calibration and pose design), whose poses
// run in memory, any subset at a time: RunCampaignPoses and EvaluateCampaign, as the
// campaign verb calls them, without its files.
class Campaign {
 public:
  Campaign(const std::string& scenario, int poses, const std::vector<std::string>& methods,
           const std::string& out_dir, const std::string& model_dir, bool tracker) {
    CampaignOverrides overrides;
    overrides.poses = poses;
    overrides.methods = MethodsFromNames(methods);
    settings_ = ResolveCampaignSettings(scenario, overrides, out_dir, model_dir);
    if (!tracker) settings_.scenario.verification.tracker = false;
    py::gil_scoped_release release;
    const PointCloud target = LoadRegistrationTarget(settings_);
    context_ = std::make_unique<CampaignContext>(PrepareCampaign(settings_, target, tracker));
  }

  const CampaignSettings& settings() const { return settings_; }
  const CampaignContext& context() const { return *context_; }

  std::vector<PoseRecord> Run(const std::optional<std::vector<int>>& poses, int threads,
                              const std::function<void(int, int)>& progress) {
    std::vector<int> indices;
    if (poses) {
      for (int i : *poses) {
        if (i < 0 || i >= settings_.verification().poses) {
          throw py::index_error("pose " + std::to_string(i) + " is not one of the campaign's " +
                                std::to_string(settings_.verification().poses));
        }
      }
      indices = *poses;
    } else {
      for (int i = 0; i < settings_.verification().poses; ++i) indices.push_back(i);
    }
    std::map<int, PoseRecord> done;
    {
      py::gil_scoped_release release;
      RunCampaignPoses(*context_, indices, threads,
                       [&](const PoseRecord& r, const PoseProgress& p) {
                         done.emplace(r.pose, r);
                         if (progress) {
                           py::gil_scoped_acquire acquire;
                           progress(p.done, p.total);
                         }
                       });
    }
    std::vector<PoseRecord> records;
    for (auto& [i, r] : done) records.push_back(std::move(r));
    return records;
  }

  CampaignResult Evaluate(const std::vector<PoseRecord>& records) const {
    return EvaluateCampaign(records, settings_);
  }

 private:
  CampaignSettings settings_;
  std::unique_ptr<CampaignContext> context_;
};

// The identification's inputs and result together (the result's JSON needs both).
struct Identification {
  std::shared_ptr<IdentifyInputs> inputs;
  IdentifyResult result;
};

// Per pose of `records`, one method's figures as numpy arrays (NaN where the method did not
// register the pose, or the record has no truth).
py::dict ErrorArrays(const std::vector<PoseRecord>& records, const std::string& method_name) {
  const RegistrationMethod method = MethodFromName(method_name);
  const auto n = static_cast<py::ssize_t>(records.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  py::array_t<int> pose(n);
  py::array_t<double> e_t({n}), e_theta({n}), translation({n, py::ssize_t{3}}),
      rotation({n, py::ssize_t{3}}), reg_t({n}), reg_theta({n}), true_t({n}), true_theta({n}),
      fitness({n});
  auto P = pose.mutable_unchecked<1>();
  auto Et = e_t.mutable_unchecked<1>(), Er = e_theta.mutable_unchecked<1>();
  auto Tr = translation.mutable_unchecked<2>(), Ro = rotation.mutable_unchecked<2>();
  auto Rt = reg_t.mutable_unchecked<1>(), Rr = reg_theta.mutable_unchecked<1>();
  auto Tt = true_t.mutable_unchecked<1>(), Tth = true_theta.mutable_unchecked<1>();
  auto F = fitness.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const PoseRecord& r = records[static_cast<std::size_t>(i)];
    P(i) = r.pose;
    Tt(i) = r.truth ? r.true_error.e_t_mm : nan;
    Tth(i) = r.truth ? r.true_error.e_theta_deg : nan;
    const MethodRecord* m = r.Method(method);
    const RegisteredTcp* reg = m && m->registered ? &*m->registered : nullptr;
    F(i) = m && m->fitness >= 0.0 ? m->fitness : nan;
    Et(i) = reg ? reg->error.e_t_mm : nan;
    Er(i) = reg ? reg->error.e_theta_deg : nan;
    for (int k = 0; k < 3; ++k) {
      Tr(i, k) = reg ? reg->error.translation_mm[k] : nan;
      Ro(i, k) = reg ? reg->error.rotation_vector_deg[k] : nan;
    }
    Rt(i) = reg && r.truth ? reg->registration_error.e_t_mm : nan;
    Rr(i) = reg && r.truth ? reg->registration_error.e_theta_deg : nan;
  }
  py::dict d;
  d["pose"] = pose;
  d["e_t_mm"] = e_t;
  d["e_theta_deg"] = e_theta;
  d["translation_mm"] = translation;
  d["rotation_vector_deg"] = rotation;
  d["registration_e_t_mm"] = reg_t;
  d["registration_e_theta_deg"] = reg_theta;
  d["true_e_t_mm"] = true_t;
  d["true_e_theta_deg"] = true_theta;
  d["fitness_m2"] = fitness;
  return d;
}

}  // namespace

PYBIND11_MODULE(twinbench, m) {
  m.doc() =
      "twinbench: verify and calibrate a robot arm's kinematics by 3D registration (the same "
      "engine as the twinbench command line).";

  // Bad input (a scenario, URDF, log, record, cloud file or argument): a ValueError subclass
  // with the engine's message, which names the file, key and problem.
  static py::exception<std::runtime_error> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const YamlError& e) {
      input_error(e.what());
    } catch (const UrdfError& e) {
      input_error(e.what());
    } catch (const MeasurementLogError& e) {
      input_error(e.what());
    } catch (const RecordError& e) {
      input_error(e.what());
    } catch (const IdentifyInputError& e) {
      input_error(e.what());
    } catch (const InputError& e) {
      input_error(e.what());
    } catch (const CloudFileError& e) {
      input_error(e.what());
    } catch (const DatasetError& e) {
      input_error(e.what());
    }
  });

  py::class_<Scenario>(m, "Scenario", "A scenario file as read and checked (LoadScenario).")
      .def_readonly("path", &Scenario::path)
      .def_readonly("seed", &Scenario::seed)
      .def_readonly("mjcf_path", &Scenario::mjcf_path)
      .def_readonly("urdf_path", &Scenario::urdf_path)
      .def_property_readonly(
          "poses", [](const Scenario& s) { return s.verification.poses; },
          "the campaign's pose count (verification.poses)")
      .def_property_readonly("methods",
                             [](const Scenario& s) { return MethodNames(s.verification.methods); })
      .def_property_readonly(
          "yaml", [](const Scenario& s) { return ResolvedScenarioYaml(s.path); },
          "the file as read, its extends: chain overlaid");
  m.def("load_scenario", &LoadScenario, py::arg("path"),
        "Reads and checks a scenario file; InputError names the file, key and problem.");

  py::class_<ErrorRecord>(m, "ErrorRecord",
                          "An error tuple dT = T_est^-1 T_fk (Eq. 5.46), in mm and deg.")
      .def_readonly("e_t_mm", &ErrorRecord::e_t_mm)
      .def_readonly("e_theta_deg", &ErrorRecord::e_theta_deg)
      .def_readonly("translation_mm", &ErrorRecord::translation_mm)
      .def_readonly("rotation_vector_deg", &ErrorRecord::rotation_vector_deg)
      .def_readonly("axis", &ErrorRecord::axis)
      .def("__repr__", [](const ErrorRecord& e) {
        return "ErrorRecord(e_t_mm=" + std::to_string(e.e_t_mm) +
               ", e_theta_deg=" + std::to_string(e.e_theta_deg) + ")";
      });
  py::class_<RegisteredTcp>(m, "RegisteredTcp")
      .def_property_readonly("T_sensor_tcp",
                             [](const RegisteredTcp& r) { return Matrix(r.T_sensor_tcp); })
      .def_readonly("error", &RegisteredTcp::error, "against FK (the estimated error tuple)")
      .def_readonly("registration_error", &RegisteredTcp::registration_error,
                    "against the true TCP (the twin's truth)");
  py::class_<MethodRecord>(m, "MethodRecord")
      .def_property_readonly("method", [](const MethodRecord& r) { return MethodName(r.method); })
      .def_readonly("converged", &MethodRecord::converged)
      .def_readonly("fitness", &MethodRecord::fitness, "m^2; -1 when no frame registered")
      .def_readonly("iterations", &MethodRecord::iterations)
      .def_readonly("frames_registered", &MethodRecord::frames_registered)
      .def_readonly("registered", &MethodRecord::registered)
      .def_readonly("ms", &MethodRecord::ms);
  py::class_<JointRecord>(m, "JointRecord", "What the robot reports at the pose (deg, Nm, kg).")
      .def_readonly("torso_deg", &JointRecord::torso_deg)
      .def_readonly("head_deg", &JointRecord::head_deg)
      .def_readonly("commanded_deg", &JointRecord::commanded_deg)
      .def_readonly("motor_deg", &JointRecord::motor_deg)
      .def_readonly("torque_nm", &JointRecord::torque_nm)
      .def_readonly("true_link_deg", &JointRecord::true_link_deg)
      .def_readonly("payload_kg", &JointRecord::payload_kg);
  py::class_<TrackerTcpRecord>(m, "TrackerTcpRecord")
      .def_readonly("error", &TrackerTcpRecord::error)
      .def_readonly("vs_truth", &TrackerTcpRecord::vs_truth)
      .def_readonly("true_error_head_frame", &TrackerTcpRecord::true_error_head_frame)
      .def_property_readonly("T_sensor_tcp",
                             [](const TrackerTcpRecord& r) { return Matrix(r.T_sensor_tcp); });
  py::class_<TrackerRecord>(m, "TrackerRecord")
      .def_readonly("seen", &TrackerRecord::seen)
      .def_readonly("head_cameras", &TrackerRecord::head_cameras)
      .def_readonly("hand_cameras", &TrackerRecord::hand_cameras)
      .def_readonly("measurement", &TrackerRecord::measurement);
  py::class_<PoseRecord>(m, "PoseRecord",
                         "What a campaign measured at one pose (a poses.jsonl line).")
      .def_readonly("pose", &PoseRecord::pose)
      .def_readonly("truth", &PoseRecord::truth)
      .def_readonly("design_candidate", &PoseRecord::design_candidate)
      .def_property_readonly("T_sensor_tcp_commanded",
                             [](const PoseRecord& r) { return Matrix(r.T_sensor_tcp_commanded); })
      .def_property_readonly("T_sensor_tcp_fk",
                             [](const PoseRecord& r) { return Matrix(r.T_sensor_tcp_fk); })
      .def_property_readonly("T_sensor_tcp_true",
                             [](const PoseRecord& r) { return Matrix(r.T_sensor_tcp_true); })
      .def_readonly("true_error", &PoseRecord::true_error)
      .def_readonly("hand_points", &PoseRecord::hand_points)
      .def_readonly("frames", &PoseRecord::frames)
      .def_readonly("methods", &PoseRecord::methods)
      .def_readonly("joints", &PoseRecord::joints)
      .def_readonly("tracker", &PoseRecord::tracker)
      .def_readonly("perception_ms", &PoseRecord::perception_ms)
      .def_readonly("pose_ms", &PoseRecord::pose_ms)
      .def(
          "method",
          [](const PoseRecord& r, const std::string& name) -> std::optional<MethodRecord> {
            const MethodRecord* record = r.Method(MethodFromName(name));
            return record ? std::optional<MethodRecord>(*record) : std::nullopt;
          },
          py::arg("name"), "The record of a method (fk-icp, sift, ...); None when it has none.")
      .def(
          "to_dict", [](const PoseRecord& r) { return ToPython(ToJson(r)); },
          "The record as its poses.jsonl line.")
      .def("__repr__", [](const PoseRecord& r) {
        return "PoseRecord(pose=" + std::to_string(r.pose) +
               ", hand_points=" + std::to_string(r.hand_points) + ")";
      });
  m.def("error_arrays", &ErrorArrays, py::arg("records"), py::arg("method") = "fk-icp",
        "Per record, one method's error figures as numpy arrays (keys: pose, e_t_mm, "
        "e_theta_deg, translation_mm (N x 3), rotation_vector_deg (N x 3), "
        "registration_e_t_mm, registration_e_theta_deg, true_e_t_mm, true_e_theta_deg, "
        "fitness_m2); NaN where the method did not register or the truth is unknown.");
  m.def(
      "read_poses",
      [](const std::string& path) {
        std::vector<PoseRecord> records;
        for (auto& [i, r] : ReadPoseLog(path)) records.push_back(std::move(r));
        return records;
      },
      py::arg("path"), "The records of a poses.jsonl a campaign wrote, by pose.");

  py::class_<ErrorBounds>(m, "ErrorBounds", "Eq. 7.1 and the table statistics (m, rad).")
      .def_readonly("count", &ErrorBounds::count)
      .def_readonly("max_e_t", &ErrorBounds::max_e_t)
      .def_readonly("mean_e_t", &ErrorBounds::mean_e_t)
      .def_readonly("std_e_t", &ErrorBounds::std_e_t)
      .def_readonly("max_e_theta", &ErrorBounds::max_e_theta)
      .def_readonly("mean_e_theta", &ErrorBounds::mean_e_theta)
      .def_readonly("std_e_theta", &ErrorBounds::std_e_theta);
  py::class_<MethodResult>(m, "MethodResult", "A method's rejection, bounds and verdict.")
      .def_property_readonly("method", [](const MethodResult& r) { return MethodName(r.method); })
      .def_property_readonly("passed", [](const MethodResult& r) { return r.verdict.pass; })
      .def_property_readonly("reasons", [](const MethodResult& r) { return r.verdict.reasons; })
      .def_property_readonly("success_percent",
                             [](const MethodResult& r) { return r.verdict.success_percent; })
      .def_property_readonly("rejected_poses",
                             [](const MethodResult& r) { return r.verdict.rejected_poses; })
      .def_property_readonly(
          "bounds", [](const MethodResult& r) { return r.verdict.bounds; },
          "Eq. 7.1 over the kept poses' estimated error tuples")
      .def_property_readonly(
          "model_bounds",
          [](const MethodResult& r) -> std::optional<ErrorBounds> {
            if (!r.model) return std::nullopt;
            return r.model->bounds;
          },
          "the identification's error model's bounds; None with too few kept poses")
      .def_readonly("mean_ms", &MethodResult::mean_ms);
  py::class_<CampaignResult>(m, "CampaignResult", "A campaign's evaluation (summary.json).")
      .def_readonly("scenario", &CampaignResult::scenario)
      .def_readonly("truth", &CampaignResult::truth)
      .def_readonly("passed", &CampaignResult::pass)
      .def_readonly("true_bounds", &CampaignResult::true_bounds)
      .def_readonly("methods", &CampaignResult::methods)
      .def(
          "method",
          [](const CampaignResult& r, const std::string& name) -> std::optional<MethodResult> {
            const MethodResult* result = r.Method(MethodFromName(name));
            return result ? std::optional<MethodResult>(*result) : std::nullopt;
          },
          py::arg("name"))
      .def(
          "to_dict", [](const CampaignResult& r) { return ToPython(ToJson(r)); },
          "The evaluation as summary.json holds it.");

  py::class_<Campaign>(m, "Campaign",
                       "A campaign prepared once (registration target, tracker calibration, "
                       "pose design); run() any subset of its poses, evaluate() the records.")
      .def(py::init<const std::string&, int, const std::vector<std::string>&, const std::string&,
                    const std::string&, bool>(),
           py::arg("scenario"), py::arg("poses") = 0,
           py::arg("methods") = std::vector<std::string>{}, py::arg("out_dir") = "",
           py::arg("model_dir") = "", py::arg("tracker") = true,
           "poses / methods: the scenario's unless given; model_dir: the hand model's folder "
           "(default out/<scenario>/model_upright_fk-icp, built when missing); tracker: False "
           "skips the tracker's calibration and measurements.")
      .def_property_readonly("poses",
                             [](const Campaign& c) { return c.settings().verification().poses; })
      .def_property_readonly(
          "methods",
          [](const Campaign& c) { return MethodNames(c.settings().verification().methods); })
      .def_property_readonly("model_dir",
                             [](const Campaign& c) { return c.settings().model_dir.string(); })
      .def_property_readonly("target_points",
                             [](const Campaign& c) { return c.context().target_points; })
      .def_property_readonly("tracker_failure",
                             [](const Campaign& c) { return c.context().tracker_failure; })
      .def("run", &Campaign::Run, py::arg("poses") = py::none(), py::arg("threads") = 0,
           py::arg("progress") = nullptr,
           "Renders and measures the given pose indices (None: all) on `threads` workers (0: the "
           "machine's cores); returns their records by pose. A pose's record depends on its "
           "index only. progress(done, total) is called after each pose.")
      .def("evaluate", &Campaign::Evaluate, py::arg("records"),
           "Rejection, bounds and verdict per method over the records (as summary.json).");

  m.def(
      "run_campaign",
      [](const std::string& scenario, const std::string& out_dir, int poses, int threads,
         bool resume, const std::vector<std::string>& methods) {
        CampaignOptions o;
        o.scenario = scenario;
        o.out_dir = out_dir;
        o.threads = threads;
        o.resume = resume;
        o.overrides.poses = poses;
        o.overrides.methods = MethodsFromNames(methods);
        py::gil_scoped_release release;
        CampaignRun run = RunCampaignJob(o);
        return std::make_pair(std::move(run.records), std::move(run.result));
      },
      py::arg("scenario"), py::arg("out_dir") = "", py::arg("poses") = 0, py::arg("threads") = 0,
      py::arg("resume") = false, py::arg("methods") = std::vector<std::string>{},
      "The campaign verb: runs (or resumes) the campaign, writing poses.jsonl as it goes, then "
      "summary.json, errors.csv and report.html in out_dir; returns (records, result).");

  py::class_<StageTime>(m, "StageTime")
      .def_readonly("stage", &StageTime::stage)
      .def_readonly("ms", &StageTime::ms);
  py::class_<RegistrationResult>(m, "RegistrationResult")
      .def_property_readonly(
          "T_target_source", [](const RegistrationResult& r) { return Matrix(r.T_target_source); },
          "maps source points into the target frame (4 x 4)")
      .def_readonly("converged", &RegistrationResult::converged)
      .def_readonly("iterations", &RegistrationResult::iterations)
      .def_readonly("fitness", &RegistrationResult::fitness, "m^2 (Sec. 6.5)")
      .def_readonly("inlier_rmse", &RegistrationResult::inlier_rmse, "m")
      .def_readonly("num_inliers", &RegistrationResult::num_inliers)
      .def_readonly("times", &RegistrationResult::times)
      .def_readonly("message", &RegistrationResult::message)
      .def_property_readonly("total_ms", &RegistrationResult::total_ms);
  m.def(
      "register",
      [](const py::array& source, const py::array& target, const std::string& method,
         const py::object& init, const std::string& config, int threads) {
        const PointCloud s = CloudFromArray(source, "source");
        const PointCloud t = CloudFromArray(target, "target");
        const std::vector<double> guess = GuessNumbers(init);
        py::gil_scoped_release release;
        return RegisterClouds(s, t, method, guess, config, threads).result;
      },
      py::arg("source"), py::arg("target"), py::arg("method") = "fk-icp",
      py::arg("init") = py::none(), py::arg("config") = "", py::arg("threads") = 0,
      "Registers source onto target (N x 3 arrays, m), as `twinbench register` does: method "
      "fk-icp, sift, fpfh, shot, cshot, or a fine residual alone (point-to-point, "
      "point-to-plane, gicp); init the guess target <- source (4 x 4, or x y z m r p y deg); "
      "config a YAML with a registration: block.");
  m.def(
      "read_cloud", [](const std::string& path) { return ArrayFromCloud(ReadCloud(path)); },
      py::arg("path"), "A point cloud file (.pcd, .ply, .xyz) as an N x 3 array (m).");

  py::class_<TreeEstimate>(m, "Estimate", "One identified parameter (SI).")
      .def_property_readonly("name", [](const TreeEstimate& e) { return e.parameter.name; })
      .def_property_readonly("unit", [](const TreeEstimate& e) { return e.parameter.unit; })
      .def_readonly("identifiable", &TreeEstimate::identifiable)
      .def_readonly("value", &TreeEstimate::value)
      .def_readonly("standard_error", &TreeEstimate::standard_error);
  py::class_<ResidualSummary>(m, "ResidualSummary", "Residuals of a fit (m, rad).")
      .def_readonly("count", &ResidualSummary::count)
      .def_readonly("rms_t", &ResidualSummary::rms_t)
      .def_readonly("max_t", &ResidualSummary::max_t)
      .def_readonly("rms_r", &ResidualSummary::rms_r)
      .def_readonly("max_r", &ResidualSummary::max_r);
  py::class_<RungResult>(m, "Rung",
                         "One rung of the identification ladder, fitted and cross-validated.")
      .def_readonly("name", &RungResult::name)
      .def_readonly("parameters", &RungResult::parameters)
      .def_readonly("rank", &RungResult::rank)
      .def_readonly("condition_number", &RungResult::condition_number)
      .def_readonly("converged", &RungResult::converged)
      .def_readonly("outliers", &RungResult::outliers)
      .def_readonly("fit", &RungResult::fit)
      .def_readonly("cv", &RungResult::cv, "held-out residuals (cross-validation)")
      .def_readonly("cross_validated", &RungResult::cross_validated)
      .def_property_readonly(
          "base", [](const RungResult& r) { return Matrix(r.base); }, "T_tracker_root at the fit");
  py::class_<KinematicTree, std::shared_ptr<KinematicTree>>(m, "Robot",
                                                            "A robot's kinematic tree (its URDF).")
      .def_property_readonly("links",
                             [](const KinematicTree& t) {
                               std::vector<std::string> names;
                               for (const TreeLink& l : t.links()) names.push_back(l.name);
                               return names;
                             })
      .def_property_readonly("joints",
                             [](const KinematicTree& t) {
                               std::vector<std::string> names;
                               for (const TreeJoint& j : t.joints()) names.push_back(j.name);
                               return names;
                             })
      .def_property_readonly(
          "variables",
          [](const KinematicTree& t) {
            std::vector<std::string> names;
            for (int j : t.variables())
              names.push_back(t.joints()[static_cast<std::size_t>(j)].name);
            return names;
          },
          "the actuated joints, in the order of q")
      .def(
          "link_pose",
          [](const KinematicTree& t, const std::string& link, const Eigen::VectorXd& q) {
            const std::optional<int> index = t.FindLink(link);
            if (!index) throw InputError("link_pose: the robot has no link " + link);
            if (q.size() != t.NumVariables()) {
              throw InputError("link_pose: q has " + std::to_string(q.size()) +
                               " values, the robot " + std::to_string(t.NumVariables()) +
                               " variables");
            }
            return Matrix(t.LinkPose(*index, q));
          },
          py::arg("link"), py::arg("q"), "The link's pose in the root frame at q (4 x 4, m).");
  m.def(
      "load_urdf",
      [](const std::string& path) { return std::make_shared<KinematicTree>(LoadUrdfTree(path)); },
      py::arg("path"), "A URDF's kinematic tree; InputError names the file and problem.");

  py::class_<IdentifyInputs, std::shared_ptr<IdentifyInputs>>(
      m, "IdentifyInputs", "An identify config's URDF, measurement log and ladder, checked.")
      .def_readonly("robot_name", &IdentifyInputs::robot_name)
      .def_property_readonly(
          "robot",
          [](const IdentifyInputs& i) { return std::const_pointer_cast<KinematicTree>(i.tree); })
      .def_property_readonly("samples",
                             [](const IdentifyInputs& i) { return i.log.samples.size(); })
      .def_property_readonly("frames",
                             [](const IdentifyInputs& i) {
                               std::vector<std::string> names;
                               for (const LogFrame& f : i.log.frames) names.push_back(f.name);
                               return names;
                             })
      .def_property_readonly("ladder",
                             [](const IdentifyInputs& i) {
                               std::vector<std::string> names;
                               for (const LadderRung& r : i.ladder) names.push_back(r.name);
                               return names;
                             })
      .def_property_readonly("has_truth",
                             [](const IdentifyInputs& i) { return i.truth.has_value(); });
  m.def(
      "load_identify",
      [](const std::string& config, const std::string& log, const std::string& truth) {
        py::gil_scoped_release release;
        return std::make_shared<IdentifyInputs>(LoadIdentifyInputs(config, log, truth));
      },
      py::arg("config"), py::arg("log") = "", py::arg("truth") = "",
      "Reads an identify config, its URDF and measurement log (log / truth override the "
      "config's) and checks that they fit together.");
  py::class_<Identification>(m, "Identification", "The ladder's result (identify.json).")
      .def_property_readonly("rungs",
                             [](const Identification& i) { return i.result.identification.rungs; })
      .def_property_readonly(
          "samples", [](const Identification& i) { return i.result.identification.samples; })
      .def_property_readonly("calibrated_urdf",
                             [](const Identification& i) { return i.result.calibrated_urdf; })
      .def_property_readonly(
          "urdf_check_t", [](const Identification& i) { return i.result.urdf_check_t; },
          "the calibrated URDF read back against the fit, worst over the samples (m)")
      .def_property_readonly("urdf_check_r",
                             [](const Identification& i) { return i.result.urdf_check_r; })
      .def_property_readonly("seconds", [](const Identification& i) { return i.result.seconds; })
      .def(
          "truth",
          [](const Identification& i, std::size_t rung) {
            const auto& truth = i.result.truth;
            if (rung >= truth.size()) throw py::index_error("no truth for this rung");
            py::list out;
            for (const EstimateTruth& t : truth[rung]) {
              out.append(t.known ? py::cast(t.value) : py::none());
            }
            return out;
          },
          py::arg("rung"),
          "Per parameter of the rung, the injected value (SI), None where unknown; "
          "empty without a truth sidecar.")
      .def(
          "to_dict",
          [](const Identification& i) { return ToPython(IdentifyJson(*i.inputs, i.result)); },
          "The result as identify.json holds it.");
  m.def(
      "identify",
      [](const std::shared_ptr<IdentifyInputs>& inputs) {
        Identification out;
        out.inputs = inputs;
        py::gil_scoped_release release;
        out.result = RunIdentify(*inputs);
        return out;
      },
      py::arg("inputs"),
      "The identify verb's ladder: every rung fitted and cross-validated, the calibrated URDF "
      "of the last checked by reading it back.");
  m.def(
      "synth_log",
      [](const std::string& config, const std::string& out_dir, int samples, unsigned seed,
         double noise_mm, double noise_deg) {
        SynthLogOptions o;
        o.config = config;
        o.out_dir = out_dir;
        o.samples = samples;
        o.seed = seed;
        o.noise_mm = noise_mm;
        o.noise_deg = noise_deg;
        py::gil_scoped_release release;
        if (RunSynthLog(o) != 0) throw InputError("synth_log: " + config + " made no log");
      },
      py::arg("config"), py::arg("out_dir"), py::arg("samples") = 300, py::arg("seed") = 1,
      py::arg("noise_mm") = 0.2, py::arg("noise_deg") = 0.1,
      "The synth-log verb: a measurement log of the config's robot at drawn errors "
      "(log.csv, truth.json, identify.yaml in out_dir).");
}
