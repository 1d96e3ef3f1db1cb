"""Tests of the Python module roboplace (docs/python.md), run by ctest (python/CMakeLists.txt).

The module is checked against hand-computed values and against the roboplace program itself
(ROBOPLACE_BINARY, set by ctest): FK and the characteristic posture's condition number as
`roboplace robot fk|info --json` print them, the plan JSON as `roboplace plan --json` prints it,
and the sweep rows as `roboplace sweep -o FILE.csv` writes them.
"""

import csv
import json
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import roboplace

ROOT = pathlib.Path(os.environ.get("ROBOPLACE_SOURCE_DIR", pathlib.Path(__file__).parents[2]))
SCENE = ROOT / "data" / "scenes" / "phantom_dual_kr6.yaml"
KR6 = ROOT / "data" / "robots" / "kuka_kr6r900sixx.urdf"
DRILL = ROOT / "data" / "tools" / "drill.yaml"
ROBOTS = sorted((ROOT / "data" / "robots").glob("*.urdf"))


def roboplace_binary():
    binary = os.environ.get("ROBOPLACE_BINARY")
    if not binary:
        pytest.skip("ROBOPLACE_BINARY is not set (ctest sets it): no program to compare with")
    return binary


def run_cli(*args):
    """Runs the roboplace program from the repository's root; returns its stdout."""
    result = subprocess.run([roboplace_binary(), *map(str, args)], cwd=ROOT, capture_output=True,
                            text=True, check=False)
    assert result.returncode == 0, result.stderr
    return result.stdout


def without_timing(plan_json):
    """The plan JSON text without its one wall-time field."""
    document = json.loads(plan_json)
    document.pop("timing")
    return document


@pytest.fixture(scope="module")
def scene():
    return roboplace.load_scene(SCENE)


@pytest.fixture(scope="module")
def default_plan(scene):
    return roboplace.plan(scene)


def random_configurations(robot, count, seed):
    rng = np.random.default_rng(seed)
    # Inside the limits, clear of them by 0.1 rad so that every branch's copy stays inside.
    return rng.uniform(robot.lower_limits + 0.1, robot.upper_limits - 0.1, size=(count, 6))


# ---- Kinematics ---------------------------------------------------------------------------


def test_fk_of_the_kr6_at_zero_is_the_hand_computed_tcp_pose():
    robot = roboplace.load_robot(KR6)
    # tool0 at q = 0: x = 0.025 + 0.455 + 0.420 + 0.080, z = 0.400 + 0.035; z_T along +x_B.
    expected = np.array([[0.0, 0.0, 1.0, 0.980],
                         [0.0, 1.0, 0.0, 0.000],
                         [-1.0, 0.0, 0.0, 0.435],
                         [0.0, 0.0, 0.0, 1.000]])
    X_BT = roboplace.fk(robot, np.zeros(6))
    assert X_BT.shape == (4, 4)
    np.testing.assert_allclose(X_BT, expected, rtol=0, atol=1e-12)


def test_fk_equals_the_programs_fk_at_random_configurations():
    robot = roboplace.load_robot(KR6, tool=DRILL)
    for q in random_configurations(robot, 5, seed=42):
        printed = json.loads(run_cli("robot", "fk", KR6, "--tool", DRILL, "--json", "--q",
                                     *[repr(v) for v in q]))
        np.testing.assert_allclose(roboplace.fk(robot, q), np.array(printed["X_BT"]), rtol=0,
                                   atol=1e-15)
        np.testing.assert_allclose(roboplace.jacobian(robot, q), np.array(printed["J"]), rtol=0,
                                   atol=1e-15)


@pytest.mark.parametrize("urdf", ROBOTS, ids=lambda p: p.stem)
def test_ik_round_trips_on_every_returned_branch(urdf):
    robot = roboplace.load_robot(urdf)
    for q in random_configurations(robot, 20, seed=42):
        X_BT = roboplace.fk(robot, q)
        solutions = roboplace.ik(robot, X_BT)
        assert solutions, f"no IK solution for a pose FK reached at q = {q}"
        for q_ik, branch in solutions:
            assert q_ik.shape == (6,)
            assert branch.count("/") == 2, branch
            np.testing.assert_allclose(roboplace.fk(robot, q_ik), X_BT, rtol=0, atol=1e-9,
                                       err_msg=f"branch {branch}")
        # The configuration FK started from is among the solutions.
        assert min(np.abs(q_ik - q).max() for q_ik, _ in solutions) < 1e-6


def test_ik_of_a_pose_out_of_reach_has_no_solution():
    robot = roboplace.load_robot(KR6)
    X_BT = np.eye(4)
    X_BT[:3, 3] = [5.0, 0.0, 0.0]
    assert roboplace.ik(robot, X_BT) == []


def test_the_condition_number_is_the_programs_at_the_characteristic_posture():
    robot = roboplace.load_robot(KR6, tool=DRILL)
    info = json.loads(run_cli("robot", "info", KR6, "--tool", DRILL, "--json"))
    length = info["characteristic_length"]
    assert robot.characteristic_length == length["L"]
    q = np.radians(length["q_deg"])
    assert roboplace.condition_number(robot, q) == pytest.approx(length["condition_number"],
                                                                 rel=1e-9)


def test_a_scene_robot_carries_the_scenes_characteristic_length(scene, default_plan):
    document = roboplace.plan_to_dict(scene, default_plan)
    for name, robot_json in zip(scene.robot_names, document["robots"]):
        robot = scene.robot(name)
        assert robot.characteristic_length == robot_json["characteristic_length"]
    # The instrument is the KR6 with the drill: the same L as loaded on its own.
    assert (scene.robot("instrument").characteristic_length ==
            roboplace.load_robot(KR6, tool=DRILL).characteristic_length)
    # Normalized with L, cond >= 1; with another L, another value.
    q = np.radians([0, -90, 90, 0, 45, 0])
    instrument = scene.robot("instrument")
    c = roboplace.condition_number(instrument, q)
    assert c >= 1.0
    assert roboplace.condition_number(instrument, q, characteristic_length=1.0) != c


# ---- Scenes and plans ---------------------------------------------------------------------


def test_a_loaded_scene_names_its_robots_trajectories_weights_and_options(scene):
    assert scene.name == "Phantom A, dual KR6"
    assert scene.robot_names == ["guide", "instrument"]
    assert scene.robot_roles == ["guide", "insert"]
    assert scene.trajectory_names == [f"T{i}" for i in range(1, 11)]
    assert (scene.weights.k1, scene.weights.k2, scene.weights.k3) == (0.1, 0.6, 0.3)
    assert scene.weights.k_clearance == 100.0
    assert (scene.options.solver, scene.options.starts, scene.options.seed) == ("auto", 8, 1)
    assert scene.options.roll == "per-trajectory"


def test_the_default_scene_plans_feasible_with_the_programs_plan_json(scene, default_plan):
    plan = default_plan
    assert plan.status == "feasible" and plan.feasible and plan.reason == ""
    printed = run_cli("plan", SCENE, "--json")
    assert without_timing(roboplace.plan_to_json(scene, plan)) == without_timing(printed)
    assert plan.to_json() == roboplace.plan_to_json(scene, plan)
    document = json.loads(printed)
    assert plan.Q == document["cost"]["Q"]
    np.testing.assert_array_equal(plan.c, document["cost"]["c"])
    np.testing.assert_array_equal(plan.phi, document["cost"]["phi"])
    assert plan.e == document["cost"]["e"]
    assert plan.base_xy.shape == (2, 2)
    for r, robot_json in enumerate(document["robots"]):
        np.testing.assert_array_equal(plan.base_xy[r], robot_json["X_WB"]["xyz"][:2])
        np.testing.assert_allclose(plan.rolls_deg[r], robot_json["roll_deg"], rtol=0, atol=1e-12)
    assert plan.rolls.shape == (2, 10)


def test_plan_options_override_the_scenes_for_that_plan_only(scene):
    plan = roboplace.plan(scene, weights=(0.2, 0.5, 0.3), starts=4, seed=3, threads=1)
    printed = run_cli("plan", SCENE, "--json", "--weights", "0.2,0.5,0.3", "--starts", "4",
                      "--seed", "3", "--threads", "1")
    assert without_timing(plan.to_json()) == without_timing(printed)
    assert plan.to_dict()["weights"]["k1"] == plan.scene.weights.k1 == 0.2
    assert (scene.weights.k1, scene.options.starts, scene.options.seed) == (0.1, 8, 1)
    # The scene as loaded has other weights than those planned: its JSON would misstate them.
    with pytest.raises(ValueError, match=r"not the scene this plan was made with: weights\.k1 0\.1 "
                                         r"\(the plan's: 0\.2\)"):
        roboplace.plan_to_json(scene, plan)


def test_the_verification_of_the_default_plan_passes_every_trajectory(scene, default_plan):
    v = roboplace.verify(scene, default_plan)
    assert v.all_pass and v.execution_rate == 1.0
    assert [t.name for t in v.trajectories] == scene.trajectory_names
    assert all(t.ok and t.failure == "" for t in v.trajectories)
    assert v.min_clearance.distance > 0.005
    assert v.min_clearance.body_a and v.min_clearance.body_b
    recorded = default_plan.verification
    assert recorded is not None
    assert recorded.min_clearance.distance == v.min_clearance.distance
    assert v.robustness is not None and v.robustness.samples == 32


def test_evaluating_the_plans_placement_gives_its_q(scene, default_plan):
    evaluation = roboplace.evaluate(scene, default_plan.placement)
    assert evaluation.status == "feasible"
    assert evaluation.Q == pytest.approx(default_plan.Q, rel=1e-12)
    assert evaluation.verification is not None and evaluation.verification.all_pass
    rebuilt = roboplace.Placement(default_plan.base_xy, list(default_plan.rolls))
    assert roboplace.evaluate(scene, rebuilt, verify=False).Q == evaluation.Q


def test_a_verification_failure_makes_the_plan_infeasible_with_the_reason(scene, default_plan):
    # Both bases at the guide's: the carts overlap.
    xy = np.array([default_plan.base_xy[0], default_plan.base_xy[0] + [0.0, 0.05]])
    evaluation = roboplace.evaluate(scene, roboplace.Placement(xy, [[0.0], [0.0]]))
    assert evaluation.status == "infeasible"
    assert evaluation.reason != ""


def test_setting_a_scenes_weight_changes_that_scene_only(scene):
    copy = scene.copy()
    copy.weights.k1 = 0.25
    copy.options.starts = 2
    assert copy.weights.k1 == 0.25 and copy.options.starts == 2
    assert scene.weights.k1 == 0.1 and scene.options.starts == 8


# ---- Sweeps -------------------------------------------------------------------------------


def test_sweep_rows_have_the_programs_csv_columns_and_values(scene, default_plan, tmp_path):
    ranges = {"k1": "0.1:0.1:0.1", "k2": "0.6:0.6:0.1", "k3": "0.3:0.3:0.1"}
    rows = roboplace.sweep(scene, jobs=1, **ranges)
    assert len(rows) == 1
    output = tmp_path / "sweep.csv"
    run_cli("sweep", SCENE, "--jobs", "1", "-o", output,
            *[arg for key, value in ranges.items() for arg in (f"--{key}", value)])
    with open(output, newline="") as file:
        printed = list(csv.DictReader(file))
    assert list(rows[0].keys()) == list(printed[0].keys()) == roboplace.sweep_columns(scene)
    for column, text in printed[0].items():
        value = rows[0][column]
        if column == "seconds":
            continue
        if isinstance(value, bool):
            assert text == ("true" if value else "false"), column
        elif isinstance(value, str):
            assert value == text, column
        elif text == "":
            assert math.isnan(value), column
        else:
            assert value == float(text), column
    # The sweep's point is the scene's weights: the same Q as the plan.
    assert rows[0]["Q"] == default_plan.Q
    assert rows[0]["execution_rate"] == 1.0 and rows[0]["feasible"] is True


def test_the_sweep_example_prints_its_table():
    example = ROOT / "python" / "examples" / "sweep_weights.py"
    result = subprocess.run([sys.executable, str(example), "--k-step", "1", "--jobs", "1",
                             "--plot", ""], capture_output=True, text=True, check=False)
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert any(line.split()[:4] == ["id", "k1", "k2", "k3"] for line in lines), result.stdout
    assert sum(1 for line in lines if line.split()[:1] in (["0"], ["1"], ["2"])) == 3


# ---- Errors -------------------------------------------------------------------------------


def test_a_missing_scene_file_raises_with_its_name():
    with pytest.raises(RuntimeError, match=r"no_such_scene\.yaml: scene file not found"):
        roboplace.load_scene(ROOT / "data" / "scenes" / "no_such_scene.yaml")


def test_a_missing_urdf_raises_with_its_name():
    with pytest.raises(RuntimeError, match=r"no_such_robot\.urdf"):
        roboplace.load_robot(ROOT / "data" / "robots" / "no_such_robot.urdf")


def test_a_negative_weight_in_a_scene_file_raises_naming_the_key():
    text = SCENE.read_text().replace("k1: 0.1,", "k1: -0.1,")
    with pytest.raises(RuntimeError, match=r"bad_weight\.yaml: weights\.k1: .*-0\.1"):
        roboplace.load_scene_from_string(text, str(SCENE.parent / "bad_weight.yaml"))


def test_bad_weights_raise_value_error_with_the_value(scene):
    with pytest.raises(ValueError, match=r"weights\.k1: must be a finite number >= 0, got -1"):
        roboplace.plan(scene, weights=(-1.0, 0.5, 0.5))
    with pytest.raises(ValueError, match=r"weights: k1, k2, k3 are all zero"):
        roboplace.plan(scene, weights=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"weights: expected \(k1, k2, k3\), got shape \(2,\)"):
        roboplace.plan(scene, weights=(0.5, 0.5))
    copy = scene.copy()
    with pytest.raises(ValueError, match=r"weights\.k2: must be a finite number >= 0, got nan"):
        copy.weights.k2 = float("nan")
    assert copy.weights.k2 == 0.6


def test_bad_options_raise_value_error_naming_the_option(scene):
    with pytest.raises(ValueError, match=r"solver: expected 'auto', 'nelder-mead' or 'ceres', "
                                         r"got 'simplex'"):
        roboplace.plan(scene, solver="simplex")
    with pytest.raises(ValueError, match=r"starts: expected 1 \.\. 100000, got 0"):
        roboplace.plan(scene, starts=0)
    with pytest.raises(ValueError, match=r"threads: expected 1 \.\. 256 or 'auto', got 300"):
        roboplace.plan(scene, threads=300)
    with pytest.raises(ValueError, match=r"--k-step: 0\.3 does not divide 1"):
        roboplace.sweep(scene, k_step="0.3")
    with pytest.raises(ValueError, match=r"no robot named 'nurse' \(robots: guide, instrument\)"):
        scene.robot("nurse")


def test_bad_arrays_raise_value_error_with_the_shape():
    robot = roboplace.load_robot(KR6)
    with pytest.raises(ValueError,
                       match=r"q: expected 6 joint positions \(rad\), got shape \(5,\)"):
        roboplace.fk(robot, np.zeros(5))
    with pytest.raises(ValueError, match=r"X_BT: expected a 4x4 homogeneous matrix, got shape "
                                         r"\(3, 4\)"):
        roboplace.ik(robot, np.eye(4)[:3])
    with pytest.raises(ValueError, match=r"X_BT: not a rigid transform"):
        roboplace.ik(robot, 2.0 * np.eye(4))
    with pytest.raises(ValueError, match=r"q: value 2 is not finite"):
        roboplace.condition_number(robot, [0.0, math.inf, 0.0, 0.0, 0.0, 0.0])


def test_a_placement_that_does_not_fit_the_scene_raises(scene):
    with pytest.raises(ValueError, match=r"placement: 1 base position\(s\), the scene has 2"):
        roboplace.evaluate(scene, roboplace.Placement([[0.0, 0.5]], [[0.0]]))
    with pytest.raises(ValueError, match=r"robot 'guide' has 3 roll\(s\), the scene "
                                         r"\(per-trajectory\) takes 10"):
        roboplace.evaluate(scene, roboplace.Placement([[-0.2, -0.6], [0.0, 0.6]],
                                                      [[0.0, 0.1, 0.2], [0.0]]))
