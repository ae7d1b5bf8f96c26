"""seaic on a Franka Panda through pylibfranka's interface, without a robot: seaic.hardware.franka's loop against the
stand-in (seaic.hardware.franka_standin, a simulated Panda), whose names are held to the installed pylibfranka's.
What is checked: the task within E_max and P_max with the monitor clean, the torque rate within libfranka's
1000 N m/s (the stand-in stops the motion beyond it, as the robot does), missed states counted and a long gap
stopped, a low command success rate stopped, the arm at rest at the end, bad setups refused before the robot
moves."""

from __future__ import annotations

import importlib.util
import inspect
import warnings

import numpy as np
import pytest

import seaic
from seaic.hardware import franka, franka_standin

needs_mujoco = pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="mujoco is missing")


@pytest.fixture(scope="module")
def panda():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the preset's lumped fingers
        return seaic.robots.get("panda")


def _run(panda, config: franka.FrankaConfig, reference=None, backend="mujoco", **stand_in):
    model, params, controller, monitor = franka.panda_setup()
    robot = franka_standin.Robot(backend=backend, **stand_in)
    try:
        report = franka.run_franka(robot, model, controller, monitor, config, reference)
    finally:
        robot.close()
    return report, robot, monitor, params


def _task(panda):
    from seaic.experiments.common import reference_for

    return reference_for(panda, panda.model)


@pytest.mark.skipif(importlib.util.find_spec("pylibfranka") is None, reason="pylibfranka is not installed")
def test_the_stand_in_has_pylibfrankas_names():
    """Every public name of the stand-in's classes is pylibfranka's (the stand-in's own extras listed), so that the
    loop tested here calls nothing a real pylibfranka.Robot lacks; the enum's members are the same."""
    import pylibfranka

    own = {"Robot": {"close", "model", "sim", "q0", "gaps", "success_rate", "period_index", "torque", "active",
                     "finished", "commands", "max_torque_rate", "robot_ip_address"}}  # fmt: skip
    for name in ("Robot", "ActiveControlBase", "Duration", "Torques", "RobotState"):
        ours, theirs = getattr(franka_standin, name), getattr(pylibfranka, name)
        names = {n for n in dir(ours) if not n.startswith("_")}
        if name in ("Torques", "RobotState", "Duration"):  # instance attributes too
            instance = ours(*([[0.0] * 7] if name == "Torques" else [0.0] if name == "Duration" else []))
            names |= {n for n in vars(instance) if not n.startswith("_")}
        missing = names - own.get(name, set()) - set(dir(theirs))
        assert not missing, f"{name}: the stand-in has {sorted(missing)}, pylibfranka.{name} does not"
    assert {m: int(v) for m, v in franka_standin.RobotMode.__members__.items()} == {
        m: int(v) for m, v in pylibfranka.RobotMode.__members__.items()
    }
    for name in ("ControlException", "NetworkException"):
        assert issubclass(getattr(pylibfranka, name), RuntimeError) and hasattr(franka_standin, name)
    params = inspect.signature(franka_standin.Robot.__init__).parameters
    assert list(params)[1:3] == ["robot_ip_address", "realtime_config"]  # pylibfranka.Robot's positional ones
    # the loop's commands are pylibfranka's own Torques when it is installed: the stand-in takes them
    assert franka._torques_type() is pylibfranka.Torques


@needs_mujoco
def test_the_task_through_libfranka_keeps_the_limits_and_the_torque_rate(panda):
    report, robot, monitor, params = _run(panda, franka.FrankaConfig(duration=6.0, record=True), _task(panda))
    assert report.ok, franka.describe(report)
    assert report.steps >= 6000 and report.missed == 0
    assert report.max_total_energy <= params.E_max * (1 + 1e-9)
    assert report.max_delivered_power <= params.P_max * (1 + 1e-9)
    assert report.max_total_energy > 0.9 * params.E_max  # the task asks for more than the limits give
    assert monitor.report.ok and monitor.report.steps == report.steps
    assert robot.max_torque_rate <= franka.MAX_TORQUE_RATE * (1 + 1e-9)
    assert robot.finished and not robot.active  # the last command finished the motion
    # gravity is the robot's: the controller sent none (its torque at rest is ~0, not G(q) ~ tens of N m)
    q_end = report.log["q"][-1]
    assert np.max(np.abs(report.log["torque"][-1])) < 0.1 * np.max(np.abs(panda.model.gravity_torques(q_end)))
    assert np.max(np.abs(report.log["qd"][-1])) < 0.05
    assert set(report.timing) == {"step", "work"} and report.timing["step"]["p50"] > 0.0


@needs_mujoco
def test_a_reference_step_is_rate_limited_where_the_robot_would_stop(panda):
    """A 5 cm step of the reference asks the spring for 50 N at once; libfranka's robot ends a motion whose torque
    jumps faster than 1000 N m/s. The step's own rate limit holds every command within it. It has priority over
    P_max (docs/controller.md, step 8): while it holds the torque the power may pass P_max, and the monitor says so;
    E_max holds, and nowhere else is the power over."""
    H0 = panda.model.forward_kinematics(panda.q0)

    def step_reference(t: float) -> np.ndarray:
        H = H0.copy()
        H[0, 3] += 0.05 if t >= 0.5 else 0.0
        return H

    report, robot, monitor, params = _run(panda, franka.FrankaConfig(duration=2.0), step_reference)
    assert report.fault_steps == 0 and report.at_rest and not report.error, franka.describe(report)
    assert report.rate_limited_steps > 0 and robot.max_torque_rate <= franka.MAX_TORQUE_RATE * (1 + 1e-9)
    assert report.monitor_violations == report.rate_held_violations  # only where the rate limit had priority
    assert report.max_total_energy <= params.E_max * (1 + 1e-9) and monitor.report.energy.count == 0
    assert report.max_delivered_power < 1.25 * params.P_max
    # and the stand-in does stop a jump, as the robot would
    direct = franka_standin.Robot()
    try:
        control = direct.start_torque_control()
        control.readOnce()
        with pytest.raises(franka_standin.ControlException, match="controller_torque_discontinuity"):
            control.writeOnce(franka_standin.Torques([2.0, 0, 0, 0, 0, 0, 0]))  # 2 N m in 1 ms: 2000 N m/s
    finally:
        direct.close()


@needs_mujoco
def test_missed_states_are_counted_and_a_long_gap_stops_the_arm(panda):
    gaps = {800: 3, 1500: 1, 2500: 12}  # period: states missed there
    report, robot, monitor, _ = _run(panda, franka.FrankaConfig(duration=4.0), _task(panda), gaps=gaps)
    assert report.missed == sum(gaps.values()) and report.longest_gap == 13
    assert report.gap_stops == 1  # 12 missed ≥ hold_periods 10; 3 and 1 are held through
    assert report.at_rest and report.fault_steps == 0 and report.monitor_violations == 0, franka.describe(report)
    assert not report.error
    # 20 or more: libfranka stops the robot itself; the loop reports it and does not go on
    report, robot, monitor, _ = _run(panda, franka.FrankaConfig(duration=2.0), _task(panda), gaps={1000: 25})
    assert "communication_constraints_violation" in report.error and not report.ok
    assert 1000 <= report.steps <= 1001 and report.monitor_violations == 0


@needs_mujoco
def test_a_low_command_success_rate_stops_the_arm(panda):
    report, _, _, _ = _run(
        panda, franka.FrankaConfig(duration=3.0), _task(panda), success_rate=lambda t: 0.5 if t > 1.0 else 1.0
    )
    assert report.success_rate_stops == 1 and report.min_success_rate == 0.5
    assert report.ok, franka.describe(report)


def test_the_pybullet_stand_in_holds_the_first_pose(panda):
    report, robot, monitor, _ = _run(panda, franka.FrankaConfig(duration=1.0, record=True), backend="pybullet")
    assert report.ok, franka.describe(report)
    assert np.max(np.abs(report.log["q"] - panda.q0)) < 1e-3  # the robot's gravity compensation, the spring at rest


def test_setups_libfranka_would_refuse_are_refused_before_the_robot_moves(panda):
    model, params, controller, monitor = franka.panda_setup()

    class NoRobot:  # any call would be a motion
        def start_torque_control(self):
            raise AssertionError("the robot was started")

    with_gravity = params.copy()
    with_gravity.gravity_compensation = True
    with pytest.raises(ValueError, match="gravity_compensation"):
        franka.run_franka(NoRobot(), model, seaic.Controller(model, with_gravity))
    no_rate = params.copy()
    no_rate.torque_rate_limit = None
    with pytest.raises(ValueError, match="torque_rate_limit"):
        franka.run_franka(NoRobot(), model, seaic.Controller(model, no_rate))
    with pytest.raises(ValueError, match="hold_periods"):
        franka.run_franka(NoRobot(), model, controller, config=franka.FrankaConfig(hold_periods=20))
    slower = params.copy()
    slower.torque_rate_limit = 200.0  # a lower limit is kept; the maker's is the most
    assert franka.franka_params(slower).torque_rate_limit == 200.0
    assert not franka.franka_params(seaic.robots.get("panda").params).gravity_compensation
    with pytest.raises(seaic.InvalidParameter, match="E_max"):
        franka.panda_setup(E_max=-1.0)
