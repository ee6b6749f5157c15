"""The Python module against the twin's truth and synthetic data with known answers.

Run by ctest (PythonModule) with PYTHONPATH at the built module and TWINBENCH_SOURCE_DIR at
the repository.
"""
import math
import os
import pathlib

import numpy as np
import pytest

import twinbench

SOURCE = pathlib.Path(os.environ.get("TWINBENCH_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
DEFAULT = str(SOURCE / "scenarios" / "default.yaml")


def rigid(rpy_deg, xyz):
    r, p, y = np.radians(rpy_deg)
    rx = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    ry = np.array([[math.cos(p), 0, math.sin(p)], [0, 1, 0], [-math.sin(p), 0, math.cos(p)]])
    rz = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    t = np.eye(4)
    t[:3, :3] = rz @ ry @ rx
    t[:3, 3] = xyz
    return t


def pose_error(a, b):
    """Translation (m) and rotation angle (rad) of a^-1 b."""
    d = np.linalg.inv(a) @ b
    angle = math.acos(max(-1.0, min(1.0, (np.trace(d[:3, :3]) - 1.0) / 2.0)))
    return np.linalg.norm(d[:3, 3]), angle


def surface(n=4000, seed=3):
    """An uneven 10 x 8 cm patch: no direction along which it slides onto itself."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-0.05, 0.05, n)
    y = rng.uniform(-0.04, 0.04, n)
    z = 0.012 * np.sin(40 * x) * np.cos(30 * y) + 0.2 * x * x + 0.5
    return np.column_stack([x, y, z])


def test_scenario_is_read_and_bad_ones_are_named(tmp_path):
    s = twinbench.load_scenario(DEFAULT)
    assert s.poses == 30
    assert s.methods == ["fk-icp"]
    assert "seed: 42" in s.yaml and "model:" in s.yaml
    bad = tmp_path / "bad.yaml"
    models = SOURCE / "models"
    bad.write_text(f"model:\n  mjcf: {models / 'twin.xml'}\n  urdf: {models / 'twin_nominal.urdf'}\n"
                   "poses:\n  - head_deg: [0, 30]\n    arm_deg: [0, 0, 0, 0, 0, 0, 0]\n"
                   "verification:\n  poses: -3\n")
    with pytest.raises(twinbench.InputError, match="bad.yaml.*verification.poses"):
        twinbench.load_scenario(str(bad))
    with pytest.raises(ValueError):  # InputError is a ValueError
        twinbench.load_scenario(str(tmp_path / "missing.yaml"))


@pytest.mark.parametrize("method", ["fk-icp", "point-to-plane", "gicp"])
def test_register_recovers_a_known_transform(method):
    target = surface()
    truth = rigid([1.5, -1.0, 2.0], [0.002, -0.0015, 0.001])  # target <- source
    # The source: the target's points moved by truth^-1, a subset of them.
    inv = np.linalg.inv(truth)
    source = (target[::2] @ inv[:3, :3].T) + inv[:3, 3]
    r = twinbench.register(source, target, method=method, threads=1)
    assert r.converged, r.message
    dt, dr = pose_error(truth, r.T_target_source)
    assert dt < 1e-5 and dr < math.radians(1e-3), (dt, dr)
    assert r.fitness < 1e-10
    assert r.num_inliers == len(source)
    assert r.T_target_source.shape == (4, 4)
    # The guess as x y z r p y (deg) is the register verb's --init too.
    r6 = twinbench.register(source, target, method=method, init=[0.002, -0.0015, 0.001, 1.5, -1.0, 2.0], threads=1)
    dt, dr = pose_error(truth, r6.T_target_source)
    assert dt < 1e-5 and dr < math.radians(1e-3)


def test_register_rejects_bad_input():
    target = surface(500)
    with pytest.raises(ValueError, match="N x 3"):
        twinbench.register(target[:, :2], target)
    bad = target.copy()
    bad[7, 1] = np.nan
    with pytest.raises(ValueError, match="point 7 is not finite"):
        twinbench.register(bad, target)
    with pytest.raises(twinbench.InputError, match="--method nope"):
        twinbench.register(target, target, method="nope")
    with pytest.raises(twinbench.InputError, match="not a rotation"):
        twinbench.register(target, target, init=np.diag([2.0, 1.0, 1.0, 1.0]))


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    # The default scenario's first poses; the hand model is built on first use (out/ under
    # the working directory, ctest's build/python).
    return twinbench.Campaign(DEFAULT, poses=3)


def test_campaign_poses_against_the_twins_truth(campaign):
    assert campaign.poses == 3 and campaign.methods == ["fk-icp"]
    assert campaign.target_points > 30000
    assert campaign.tracker_failure is None
    calls = []
    records = campaign.run([0, 2], threads=2, progress=lambda done, total: calls.append((done, total)))
    assert [r.pose for r in records] == [0, 2]
    assert sorted(calls) == [(1, 2), (2, 2)]
    for r in records:
        assert r.truth and r.hand_points > 1000
        fk = r.method("fk-icp")
        assert fk.converged and fk.registered is not None
        # The registered TCP against the twin's true TCP, from the matrices themselves.
        dt, dr = pose_error(r.T_sensor_tcp_true, fk.registered.T_sensor_tcp)
        assert dt < 1e-3 and dr < math.radians(0.2)
        assert fk.registered.registration_error.e_t_mm == pytest.approx(dt * 1e3, abs=1e-6)
        # The estimated error tuple is the true one within the registration's error.
        assert abs(fk.registered.error.e_t_mm - r.true_error.e_t_mm) < 1.0
        assert r.joints.commanded_deg.shape == (7,)
        # The tracker measured the pose; where it saw both targets, its TCP is near the truth.
        assert r.tracker is not None
        if r.tracker.seen:
            assert r.tracker.measurement.vs_truth.e_t_mm < 2.0
        line = r.to_dict()
        assert line["pose"] == r.pose and line["hand_points"] == r.hand_points
    # A pose's record depends on its index only: pose 2 alone is the same record.
    again = campaign.run([2], threads=1)[0].method("fk-icp")
    first = records[1].method("fk-icp")
    assert np.array_equal(again.registered.T_sensor_tcp, first.registered.T_sensor_tcp)
    assert (again.fitness, again.iterations) == (first.fitness, first.iterations)
    arrays = twinbench.error_arrays(records, "fk-icp")
    assert arrays["pose"].tolist() == [0, 2]
    assert arrays["translation_mm"].shape == (2, 3)
    assert np.all(arrays["registration_e_t_mm"] < 1.0)
    with pytest.raises(IndexError):
        campaign.run([3])


def test_campaign_evaluation(campaign):
    records = campaign.run(threads=2)
    result = campaign.evaluate(records)
    fk = result.method("fk-icp")
    assert fk is not None and fk.bounds.count + len(fk.rejected_poses) == 3
    # Eq. 7.1's bound over the kept poses is the largest estimated e_t among them.
    kept = [r for r in records if r.pose not in fk.rejected_poses]
    largest = max(r.method("fk-icp").registered.error.e_t_mm for r in kept)
    assert fk.bounds.max_e_t * 1e3 == pytest.approx(largest, rel=1e-9)
    summary = result.to_dict()
    assert summary["verdict"] == ("pass" if result.passed else "fail")
    assert "fk-icp" in summary["methods"]


def test_urdf_and_identification_ladder(tmp_path):
    config = str(SOURCE / "scenarios" / "identify" / "panda.yaml")
    twinbench.synth_log(config, str(tmp_path), samples=120, seed=5)
    inputs = twinbench.load_identify(str(tmp_path / "identify.yaml"))
    assert inputs.samples == 120 and inputs.has_truth
    robot = inputs.robot
    assert len(robot.variables) == 7
    q = np.zeros(len(robot.variables))
    assert robot.link_pose(robot.links[-1], q).shape == (4, 4)
    result = twinbench.identify(inputs)
    assert len(result.rungs) == len(inputs.ladder) >= 3
    last = result.rungs[-1]
    assert last.converged and last.cross_validated
    # The noise is 0.2 mm: the full model fits to it, held out as well.
    assert last.fit.rms_t < 0.5e-3 and last.cv.rms_t < 0.6e-3
    assert result.rungs[0].fit.rms_t > 2 * last.fit.rms_t
    # Offsets against the injected truth, within 4 standard errors.
    truth = result.truth(len(result.rungs) - 1)
    judged = 0
    for estimate, value in zip(last.parameters, truth):
        if value is not None and estimate.identifiable and estimate.name.startswith("offset."):
            assert abs(estimate.value - value) < 4 * estimate.standard_error + 1e-5, estimate.name
            judged += 1
    assert judged >= 5
    assert "<robot" in result.calibrated_urdf
    assert result.urdf_check_t < 1e-6
    assert result.to_dict()["schema"].startswith("twinbench.identify/")
    urdf = tmp_path / "calibrated.urdf"
    urdf.write_text(result.calibrated_urdf)
    assert len(twinbench.load_urdf(str(urdf)).variables) == 7
    with pytest.raises(twinbench.InputError, match="nope.urdf"):
        twinbench.load_urdf(str(tmp_path / "nope.urdf"))


def test_readme_example_runs(capsys, monkeypatch):
    readme = (SOURCE / "README.md").read_text()
    section = readme[readme.index("## Python"):]
    code = section[section.index("```python\n") + len("```python\n"):]
    code = code[:code.index("```")]
    monkeypatch.chdir(SOURCE)
    exec(compile(code, "README.md (Python)", "exec"), {})
    printed = capsys.readouterr().out
    assert printed.count("hand points") == 3
    assert "verdict: " in printed
    assert "gicp: True residual" in printed
    residual = float(printed.split("gicp: True residual")[1].split()[0])
    assert residual < 1e-5
    assert printed.count("held-out RMS") >= 3
    print(printed)
