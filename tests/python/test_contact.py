"""Contact awareness in closed loop: the momentum observer against a known tip force (the Fig. 8 pulse) on
PyBullet and MuJoCo, collision detection and the reactions against the phantom, the wrench feedforward's
force task (seaic.contact), and the parameters' checks from Python."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import seaic
from seaic import contact
from seaic import experiments as ex

GAIN = 50.0  # 1/s: time constant 20 ms


def _pulse_run(backend: str, drive_inertia_scale: float):
    params = ex.lwr4_paper_setup(drive_inertia_scale)[1]
    params.contact = seaic.ContactParams(observer_gain=GAIN)
    cfg = ex.RunConfig(duration=17.0, drive_inertia_scale=drive_inertia_scale, params=params, backend=backend)
    r = ex.run_tanks(cfg)  # −10 N along base y at the tip from 15 s to 16 s
    c = r.columns
    model = seaic.lwr4()
    f_base = np.array([model.forward_kinematics(q)[:3, :3] @ w[3:] for q, w in zip(c["q"], c["external_wrench"])])
    return c["time"], f_base


@pytest.mark.parametrize(
    "backend, scale", [("pybullet", 0.0), ("mujoco", 1.0)], ids=["pybullet-bare-links", "mujoco-with-drives"]
)
def test_estimated_tip_force_matches_the_applied_pulse(backend, scale, quote):
    """Where the simulated arm is the controller's model (PyBullet's bare links; MuJoCo with the drives as
    armature), the TCP force estimate is within 5 % of the applied −10 N after 5 time constants, and zero
    mean without contact."""
    t, f = _pulse_run(backend, scale)
    applied = np.array([0.0, -10.0, 0.0])
    during = (t >= 15.0 + 5.0 / GAIN) & (t < 16.0)
    error = np.max(np.linalg.norm(f[during] - applied, axis=1)) / 10.0
    quiet = (t > 6.0) & (t < 15.0)
    mean_quiet = np.linalg.norm(np.mean(f[quiet], axis=0))
    print(f"\n{backend}: pulse error <= {100 * error:.2f} % of 10 N; no contact: mean {mean_quiet:.4f} N")
    assert error < 0.05
    assert mean_quiet < 0.05  # N: zero mean (0.5 % of the pulse)
    quote(f"observer.pulse_{backend}", f"{100 * error:.1f} %")
    quote(f"observer.quiet_{backend}", f"{mean_quiet:.0e} N")


def test_model_error_reads_as_an_external_force(quote):
    """On PyBullet with the drives as rotor tensors (heavier than the model, which carries them as armature), the
    free-motion estimate is model error: it scatters by newtons where the exact plants read zero."""
    t, f = _pulse_run("pybullet", 1.0)
    quiet = (t > 6.0) & (t < 15.0)
    scatter = float(np.sqrt(np.mean(np.sum((f[quiet] - f[quiet].mean(axis=0)) ** 2, axis=1))))
    print(f"\npybullet with the drives: free-motion estimate scatters by {scatter:.2f} N (RMS about its mean)")
    assert scatter > 0.5  # the drive approximation shows; the exact plants' mean stays below 0.05 N
    quote("observer.scatter_pybullet_drives", f"{scatter:.0f} N")


@pytest.fixture(scope="module", params=["pybullet", "mujoco"])
def bench(request):
    return contact.run_contact(contact.ContactConfig(backend=request.param))


def test_every_reaction_detects_within_20_ms_and_retract_or_stop_lower_the_peak(bench):
    print("\n" + contact.table(bench))
    assert contact.verdict(bench) == []
    s = {name: r.summary for name, r in bench["reactions"].items()}
    for name, v in s.items():
        assert v["detection_delay_s"] is not None and 0.0 <= v["detection_delay_s"] <= 0.02, (name, v)
        assert not v["false_detection_before_contact"]
    assert s["retract"]["peak_force_N"] < s["none"]["peak_force_N"]
    assert s["stop"]["peak_force_N"] < s["none"]["peak_force_N"]
    assert s["retract"]["final_force_N"] < 1.0 and s["stop"]["final_force_N"] < 1.0  # let go of the plate
    assert s["none"]["final_force_N"] > 5.0  # still pressing


def test_wrench_feedforward_pushes_with_the_commanded_force(bench):
    fb = bench["feedforward"].summary
    assert abs(fb["steady_error_relative"]) < 0.10
    assert abs(fb["estimated_force_N"] - fb["steady_force_N"]) < 0.05 * fb["commanded_N"]
    assert abs(fb["steady_tank_drain_W"]) < 1e-3  # at rest: nothing moves, nothing is paid


def test_contact_params_from_python():
    p = seaic.ControllerParams.paper(7)
    p.contact = seaic.ContactParams(observer_gain=50.0, force_threshold=10.0, reaction="retract")
    assert p.contact.reaction == seaic.ContactReaction.retract
    with pytest.raises(AttributeError):
        p.contact.observer_gain = 5.0  # read-only: assign a new ContactParams
    with pytest.raises(seaic.InvalidParameter, match="unknown reaction"):
        seaic.ContactParams(reaction="bounce")
    bad = p.copy()
    bad.contact = seaic.ContactParams(reaction="stop", observer_gain=50.0)
    with pytest.raises(seaic.InvalidParameter) as e:
        bad.validate(7)
    assert e.value.parameter == "contact.reaction"
    with pytest.raises(TypeError):
        p.contact = {"observer_gain": 1.0}
    with pytest.raises(seaic.InvalidParameter):
        p.wrench_feedforward = np.zeros(5)
    model = seaic.lwr4()
    c = seaic.Controller(model, p)
    q = np.asarray(seaic.robots.ELBOW_LOW)
    c.set_reference(model.forward_kinematics(q))
    c.reset(q)
    c.step(q, np.zeros(7))
    t = c.telemetry_dict()
    assert t["external_torque"].shape == (7,) and t["external_wrench"].shape == (6,)
    assert not t["contact"] and np.isnan(t["contact_time"])
    c.release_contact()


def test_cli_contact(tmp_path):
    out = tmp_path / "c"
    r = subprocess.run(
        [sys.executable, "-m", "seaic", "run", "contact", "--sim", "mujoco", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    import json

    s = json.loads((out / "summary.json").read_text())["contact"]
    assert set(s["reactions"]) == set(contact.REACTIONS)
    for v in s["reactions"].values():
        assert "detection_delay_s" in v and "peak_force_N" in v
    assert {"commanded_N", "steady_force_N"} <= set(s["feedforward"])
