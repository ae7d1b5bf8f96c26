"""Safety evidence at scale: randomized closed-loop episodes in C++, run as campaigns on Dask.

An episode is plain data (a JSON-able dict, ``draw_spec``): the robot preset, the controller's parameters
that differ from the preset's, the start, the reference schedule and the disturbances. ``run_episode(spec)``
runs it in C++ (``seaic._core.run_episode``: the model's exact dynamics with its armature, integrated with
``substeps`` semi-implicit Euler steps per period, the controller, the independent ``EnergyMonitor``; no
Python per step) and returns its invariant maxima as a dict.

**The randomization** (``draw_spec(episode, seed, robot, duration)``; the stream is seeded by (seed, episode),
so an episode id replays exactly):

- start: the preset's q0 plus U(−0.3, 0.3) rad per joint, inside the joint limits; q̇ N(0, 0.2²) rad/s;
- gains: K_t = U(200, 2000)·diag(U(0.8, 1.2)) N/m, K_o = U(20, 200)·diag(U(0.8, 1.2)) N·m/rad, the preset's B
  times U(0.5, 2), a posture spring in half (K_q = U(0, 1)·the preset's);
- limits: E_max U(0.25, 2.5) J, P_max U(2, 80) W; tanks U(0.5, 12) J, ε U(0.05, 0.4) J; the tank policy
  per_joint 40 %, shared 30 %, budgeted 30 % (budget U(0, 10) J at U(5, 100) % of P_max);
- contact awareness in half (observer U(20, 200) /s, a force threshold U(3, 20) N, one of the four reactions),
  a wrench feedforward (up to 1 N·m, 10 N) in a fifth;
- reference: 0-3 steps at random times of up to 0.5 m and 90°, plus a sway of up to 0.3 m along a random
  direction with a period of 2-8 s;
- disturbances: 0-3 pushes at the tip of 0.2-1 s and up to 40 N; in 30 % each: measurement noise (up to 1 mrad,
  0.01 rad/s), dropped cycles (up to 2 %), period jitter (up to ±20 %), Coulomb friction (up to 1 N·m);
- the controller's ``position_noise`` (the tank guard's noise margin) is 5 σ of the drawn position noise;
- (randomization 2, a stream of its own) the preset's torque limits scaled by U(0.3, 1) in 30 %, a torque-rate
  limit U(200, 5000) N·m/s in 30 %, and in 15 % tanks emptied on purpose: ε U(1, 100) µJ, U(1, 50) mJ above it
  at the start, dropped cycles (2-10 %), and an overdraft tolerance of U(1, 10) mJ for the deficit that a
  forecast error (friction, coupling, a held torque) can leave at such an ε;
- (randomization 3, a stream of its own) model error in half the episodes: the plant's drives U(0, 2) times the
  model's armature per joint, its link masses (and inertias) U(0.9, 1.1) times the model's per link in half of
  those, a payload error in 30 % of them (told U(0.2, 2) kg and carried U(0, 2) times it, or told none and carried
  U(0.2, 2) kg), and the controller's ``armature_certainty`` U(0, 1) instead of the preset's in half. The row
  records the plant (``armature_ratio_min``/``_max``, ``link_mass_error``, ``payload_error_kg``) and
  ``run_episode`` checks the stop's promise on the plant's own energy;
- (randomization 4, a stream of its own) the safety functions in 30 % each, with a reference that tries to break
  them: a joint-range barrier (margin U(0.05, 0.3) rad, at least what the torque limits allow) with the posture
  rest and a reference pose U(0.2, 0.5) rad past a limit of a random joint (K_q U(2, 20) N·m/rad); a zone (a plane
  U(0.05, 0.25) m below the start's TCP, tilted up to 30°, margin U(0.02, 0.08) m) with a reference step
  U(0.1, 0.3) m through it; a TCP speed limit U(0.1, 0.5) m/s with a sway asking U(1, 3) times it. The row records
  how close each came (``joint_limit_excess_rad``, ``zone_excess_m``, ``speed_excess_m_per_s``; empty when off);
  half the zones hold one or two link frames as well;
- (randomization 5, a stream of its own) a protective stop in 25 %, at U(0.2, 0.8) of the duration, category 1 or 2,
  resumed U(0.5, 3) s later in half. ``run_episode`` checks that it delivers no power while it brakes and, where its
  bounds' assumptions hold (``stop_judged``), that the plant's TCP is at rest no later and no farther than the
  bounds reported as it began (``stop_time_bound_s``, ``stop_time_to_rest_s``, ``stop_distance_bound_m``,
  ``stop_distance_m``).

A campaign (``run_campaign``; ``seaic campaign``) draws N episodes, runs them on a ``dask.distributed``
cluster (a ``LocalCluster`` of worker processes on 127.0.0.1 by default, or a running scheduler, TLS
supported), streams each result to ``episodes.csv`` as it arrives (resumable: ids already there are skipped)
and writes ``summary.json``: the invariant maxima, the worst episodes and their replay commands. A Dask
scheduler runs whatever code its clients send: reach one only from machines and users you trust
(docs/safety.md, "Safety evidence").
"""

from __future__ import annotations

import contextlib
import csv
import dataclasses
import functools
import hashlib
import json
import logging
import os
import re
import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any, Callable, Optional

import numpy as np

import seaic

from . import _core, robots
from .outputs import deferred_interrupt

#: The plant's model error, recorded from the spec (here, not by the C++ runner), after the position errors.
PLANT_COLUMNS = (
    "armature_certainty",
    "armature_ratio_min",
    "armature_ratio_max",
    "link_mass_error",
    "payload_error_kg",
)
#: The runner's result fields, in its order (seaic/sim/campaign.hpp, for_each_result_field: the one list of them).
_RESULT_FIELDS = tuple(_core.episode_result_fields())
_AFTER = _RESULT_FIELDS.index("max_position_error_m") + 1
#: The result columns of episodes.csv, in order: the episode id, the runner's fields with the plant's columns
#: after the position errors.
COLUMNS = ("episode", *_RESULT_FIELDS[:_AFTER], *PLANT_COLUMNS, *_RESULT_FIELDS[_AFTER:])


# ---------------------------------------------------------------------------- episodes as data
def _rotation(rng, max_angle: float) -> np.ndarray:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    a = rng.uniform(0.0, max_angle)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def draw_spec(episode: int, seed: int = 0, robot: str = "lwr4", duration: float = 10.0) -> dict:
    """Episode ``episode`` of campaign ``seed`` on preset ``robot`` (the randomization in the module's doc)."""
    # Longer than 60 lines: the draws in the order the stream makes them, which is what a seed means (split up, a
    # reordering would silently change every campaign), written out as the module's docstring lists them.
    if robot not in robots.names():
        raise ValueError(f"robot: '{robot}' is not one of {', '.join(robots.names())}")
    rng = np.random.default_rng([int(seed), int(episode)])
    r = _robot(robot)
    n = r.model.dof
    lo, hi = np.asarray(r.model.lower_limits), np.asarray(r.model.upper_limits)
    q0 = np.clip(np.asarray(r.q0) + rng.uniform(-0.3, 0.3, n), lo + 1e-3, hi - 1e-3)
    p: dict[str, Any] = {
        "K_t": np.diag(rng.uniform(200, 2000) * rng.uniform(0.8, 1.2, 3)).tolist(),
        "K_o": np.diag(rng.uniform(20, 200) * rng.uniform(0.8, 1.2, 3)).tolist(),
        "B": (np.asarray(r.params.B) * rng.uniform(0.5, 2.0)).tolist(),
        "E_max": rng.uniform(0.25, 2.5),
        "P_max": rng.uniform(2.0, 80.0),
        "tank_initial_energy": rng.uniform(0.5, 12.0),
        "tank_epsilon": rng.uniform(0.05, 0.4),
    }
    base_Kq = r.params.K_q
    p["K_q"] = (
        (np.asarray(base_Kq) * rng.uniform(0, 1)).tolist() if base_Kq is not None and rng.uniform() < 0.5 else None
    )
    policy = rng.uniform()
    p["tank_policy"] = "per_joint" if policy < 0.4 else ("shared" if policy < 0.7 else "budgeted")
    if p["tank_policy"] == "budgeted":
        p["tank_budget"] = rng.uniform(0.0, 10.0)
        p["tank_refill_power"] = rng.uniform(0.05, 1.0) * p["P_max"]
    contact = None
    if rng.uniform() < 0.5:
        contact = {
            "observer_gain": rng.uniform(20.0, 200.0),
            "force_threshold": rng.uniform(3.0, 20.0),
            "reaction": ("none", "lower_limits", "retract", "stop")[int(rng.integers(0, 4))],
            "contact_E_max": rng.uniform(0.2, 1.0) * p["E_max"],
            "contact_P_max": rng.uniform(0.2, 1.0) * p["P_max"],
            "retract_distance": rng.uniform(0.01, 0.1),
        }
    if rng.uniform() < 0.2:
        p["wrench_feedforward"] = np.concatenate([rng.uniform(-1, 1, 3), rng.uniform(-10, 10, 3)]).tolist()
    H0 = r.model.forward_kinematics(q0)
    times, poses = [], []
    for t in np.sort(rng.uniform(0.0, duration, int(rng.integers(0, 4)))):
        H = H0.copy()
        d = rng.normal(size=3)
        H[:3, 3] += rng.uniform(0.0, 0.5) * d / np.linalg.norm(d)
        H[:3, :3] = _rotation(rng, np.pi / 2) @ H0[:3, :3]
        times.append(float(t))
        poses.append(H.tolist())
    sway = rng.normal(size=3)
    pushes = []
    for _ in range(int(rng.integers(0, 4))):
        start = rng.uniform(0.0, duration)
        f = rng.normal(size=3)
        pushes.append([start, start + rng.uniform(0.2, 1.0)] + (rng.uniform(0, 40) * f / np.linalg.norm(f)).tolist())
    spec = {
        "robot": robot,
        "episode": int(episode),
        "seed": int(seed),
        "params": p,
        "contact": contact,
        "q0": q0.tolist(),
        "qd0": _start_speed(r, q0, rng.normal(0.0, 0.2, n), 0.5 * p["E_max"]).tolist(),
        "duration": float(duration),
        "substeps": 1,
        "reference_times": times,
        "reference_poses": poses,
        "sway_amplitude": (rng.uniform(0.0, 0.3) * sway / np.linalg.norm(sway)).tolist(),
        "sway_period": rng.uniform(2.0, 8.0),
        "pushes": pushes,
        "noise_q": rng.uniform(0, 1e-3) if rng.uniform() < 0.3 else 0.0,
        "noise_qd": rng.uniform(0, 1e-2) if rng.uniform() < 0.3 else 0.0,
        "drop_probability": rng.uniform(0, 0.02) if rng.uniform() < 0.3 else 0.0,
        "jitter": rng.uniform(0, 0.2) if rng.uniform() < 0.3 else 0.0,
        "coulomb": [rng.uniform(0, 1.0)] if rng.uniform() < 0.3 else [0.0],
        "noise_seed": int(rng.integers(1, 2**62)),
        "fault_power": 0.0,
    }
    # The tank guard's noise margin: 5 σ of the position noise (a controller configured for its encoders' noise;
    # drawn after everything else, so that an episode id draws what it drew before this field existed).
    p["position_noise"] = 5.0 * spec["noise_q"]
    p["velocity_noise"] = 5.0 * spec["noise_qd"]  # the inertia check's margin (randomization 3)
    _draw_limits(np.random.default_rng([int(seed), int(episode), 1]), r, spec)
    _draw_model_error(np.random.default_rng([int(seed), int(episode), 2]), r, spec)
    _draw_safety_functions(np.random.default_rng([int(seed), int(episode), 3]), r, spec)
    _draw_stop(np.random.default_rng([int(seed), int(episode), 5]), spec)
    return spec


def _draw_stop(rng, spec: dict) -> None:
    """A protective stop (a stream of its own): in 25 % of the episodes, requested at 20-80 % of the duration in
    category 1 or 2, and in half of those resumed 0.5-3 s later (within the episode)."""
    if rng.uniform() >= 0.25:
        return
    duration = float(spec["duration"])
    spec["stop_time"] = float(rng.uniform(0.2, 0.8)) * duration
    spec["stop_category"] = int(rng.integers(1, 3))
    if rng.uniform() < 0.5:
        resume = spec["stop_time"] + float(rng.uniform(0.5, 3.0))
        if resume < duration:
            spec["resume_time"] = resume


def _draw_safety_functions(rng, r: robots.Robot, spec: dict) -> None:
    """The safety functions and references that try to break them (randomization 4, a stream of its own): in 30 %
    each, a joint-range barrier (the reference pose and the posture rest 0.2-0.5 rad past a limit of a random
    joint), a zone (a plane 0.05-0.25 m below the start's TCP, tilted up to 30°, a reference step 0.1-0.3 m through
    it; in half of them one or two link frames held as well, _draw_zone_frames), a TCP speed limit of 0.1-0.5 m/s
    with a sway that asks up to 3 times it."""
    p, n = spec["params"], r.model.dof
    lo, hi = np.asarray(r.model.lower_limits), np.asarray(r.model.upper_limits)
    q0 = np.asarray(spec["q0"])
    duration = float(spec["duration"])
    H0 = np.asarray(r.model.forward_kinematics(q0))
    if rng.uniform() < 0.3:
        preset = getattr(r, "torque_limits", None)
        limits = np.asarray(p.get("torque_limit", preset if preset is not None else [np.inf] * n), dtype=float)
        least = 2.0 * np.sqrt(2.0) * p["E_max"] / float(np.min(limits))  # the validation's least margin
        margin = max(1.05 * least, float(rng.uniform(0.05, 0.3)))
        j = int(rng.integers(0, n))
        ranges = (hi - lo)[np.isfinite(hi - lo)]
        if np.isfinite(lo[j]) and np.isfinite(hi[j]) and margin <= 0.5 and np.all(ranges > 2.0 * margin + 0.1):
            p["joint_limit_margin"] = margin
            target = q0.copy()
            past = float(rng.uniform(0.2, 0.5))
            target[j] = hi[j] + past if rng.uniform() < 0.5 else lo[j] - past
            p["q_rest"] = target.tolist()
            p["K_q"] = (float(rng.uniform(2.0, 20.0)) * np.eye(n)).tolist()
            spec["reference_times"].append(float(rng.uniform(0.0, 0.5 * duration)))
            spec["reference_poses"].append(np.asarray(r.model.forward_kinematics(target)).tolist())
    if rng.uniform() < 0.3:
        tilt = _rotation(rng, np.pi / 6)
        normal = tilt @ np.array([0.0, 0.0, 1.0])
        point = H0[:3, 3] - float(rng.uniform(0.05, 0.25)) * normal
        margin = float(rng.uniform(0.02, 0.08))
        p["zones"] = [{"normal": normal.tolist(), "point": point.tolist(), "margin": margin}]
        frames = _draw_zone_frames(
            np.random.default_rng([int(spec["seed"]), int(spec["episode"]), 4]), r, q0, normal, point, margin
        )
        if frames:
            p["zones"][0]["frames"] = frames
        H = H0.copy()
        H[:3, 3] = point - float(rng.uniform(0.1, 0.3)) * normal
        spec["reference_times"].append(float(rng.uniform(0.0, 0.5 * duration)))
        spec["reference_poses"].append(H.tolist())
    if rng.uniform() < 0.3:
        limit = float(rng.uniform(0.1, 0.5))
        p["tcp_speed_limit"] = limit
        period = float(rng.uniform(1.0, 4.0))  # a sway asking up to 3 times the limit: 2π A/T
        amplitude = min(0.3, float(rng.uniform(1.0, 3.0)) * limit * period / (2.0 * np.pi))
        d = rng.normal(size=3)
        spec["sway_amplitude"] = (amplitude * d / np.linalg.norm(d)).tolist()
        spec["sway_period"] = period
    order = np.argsort(spec["reference_times"], kind="stable")  # the schedule stays in time order
    spec["reference_times"] = [spec["reference_times"][i] for i in order]
    spec["reference_poses"] = [spec["reference_poses"][i] for i in order]


def _draw_zone_frames(rng, r: robots.Robot, q0, normal, point, margin: float) -> list[str]:
    """In half the zones (a stream of its own, so that the rest of the episode draws what it drew before), one or
    two link frames the zone holds as well as the TCP: drawn among the links (the lumped ones included: a hand, a
    finger) whose origin starts inside the zone beyond its margin, the tip link's own frame (the TCP) left out."""
    if rng.uniform() >= 0.5:
        return []
    m = r.model
    inside = [
        name
        for name in m.frame_names()
        if name not in (m.tip_link, "tcp")
        and float((np.asarray(m.link_pose(q0, name))[:3, 3] - point) @ normal) > margin + 0.01
    ]
    if not inside:
        return []
    count = min(len(inside), int(rng.integers(1, 3)))
    return [inside[i] for i in sorted(rng.choice(len(inside), size=count, replace=False))]


def _draw_model_error(rng, r: robots.Robot, spec: dict) -> None:
    """The plant differs from the controller's model (randomization 3, a stream of its own): the drives' armature,
    the link masses, the payload; and the armature certainty the controller declares. In ``spec["plant"]``."""
    n = r.model.dof
    plant: dict[str, Any] = {"armature_ratio": [1.0] * n, "link_mass_scale": None, "payload": None}
    spec["plant"] = plant
    if rng.uniform() >= 0.5:
        return
    plant["armature_ratio"] = rng.uniform(0.0, 2.0, n).tolist()
    if rng.uniform() < 0.5:
        plant["link_mass_scale"] = rng.uniform(0.9, 1.1, 64).tolist()  # one per <inertial>, in document order
    if rng.uniform() < 0.3:
        com = [float(rng.uniform(-0.03, 0.03)), float(rng.uniform(-0.03, 0.03)), float(rng.uniform(0.0, 0.1))]
        if rng.uniform() < 2.0 / 3.0:
            told = float(rng.uniform(0.2, 2.0))
            carried = told * float(rng.uniform(0.0, 2.0))
        else:
            told, carried = 0.0, float(rng.uniform(0.2, 2.0))
        spec["params"]["payload"] = {"mass": told, "com": com}
        plant["payload"] = {"mass": carried, "com": com}
    if rng.uniform() < 0.5:
        spec["params"]["armature_certainty"] = float(rng.uniform(0.0, 1.0))


def _payload(d: Optional[dict]) -> seaic.Payload:
    """A point-mass-like payload from a spec dict: its inertia that of a 5 cm solid sphere of its mass."""
    if not d or d["mass"] <= 0.0:
        return seaic.Payload()
    m = float(d["mass"])
    return seaic.Payload(mass=m, com=np.asarray(d["com"], dtype=float), inertia=0.4 * m * 0.05**2 * np.eye(3))


def _scaled_links_urdf(path: str, scales: list[float]) -> str:
    """The URDF at ``path`` with link i's mass and inertia (in document order) times scales[i]."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    for i, inertial in enumerate(root.iter("inertial")):
        s = scales[i % len(scales)]
        mass = inertial.find("mass")
        if mass is not None:
            mass.set("value", repr(float(mass.get("value", "0")) * s))
        inertia = inertial.find("inertia")
        if inertia is not None:
            for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"):
                if k in inertia.attrib:
                    inertia.set(k, repr(float(inertia.get(k, "0")) * s))
    return ET.tostring(root, encoding="unicode")


def plant_of(spec: dict) -> tuple[Optional[seaic.RobotModel], dict]:
    """The episode's plant model (None: the controller's own) and the runner's model-error fields."""
    r = _robot(spec["robot"])
    plant = spec.get("plant") or {}
    ratio = np.asarray(plant.get("armature_ratio") or [1.0] * r.model.dof, dtype=float)
    scales = plant.get("link_mass_scale")
    told = _payload(spec["params"].get("payload"))
    carried = _payload(plant["payload"]) if plant.get("payload") else told
    certainty = float(spec["params"].get("armature_certainty", r.params.armature_certainty))
    fields = {
        "plant_payload": carried,
        "plant_gravity_exact": scales is None and carried.mass == told.mass,
        "plant_within_declared": bool(np.all(ratio >= certainty) and (scales is None or min(scales) >= 1.0))
        and carried.mass >= told.mass,
        "plant_not_heavier": bool(np.all(ratio <= 1.0) and (scales is None or max(scales) <= 1.0))
        and carried.mass <= told.mass,
    }
    if np.all(ratio == 1.0) and scales is None:
        return None, fields
    armature = ratio * np.asarray(r.armature, dtype=float)
    if scales is None:
        return r.model.with_armature(armature), fields
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
        model = seaic.RobotModel.from_urdf_string(
            _scaled_links_urdf(r.urdf_path, scales),
            r.base_link,
            r.tip_link,
            armature=armature,
            locked_joints=dict(r.model.locked_joints),
        )
    return model, fields


def model_error_columns(spec: dict) -> dict:
    """The row's record of the episode's model error."""
    r = _robot(spec["robot"])
    plant = spec.get("plant") or {}
    ratio = np.asarray(plant.get("armature_ratio") or [1.0] * r.model.dof, dtype=float)
    scales = plant.get("link_mass_scale")
    told = (spec["params"].get("payload") or {}).get("mass", 0.0)
    carried = (plant.get("payload") or {}).get("mass", told) if plant.get("payload") else told
    return {
        "armature_certainty": float(spec["params"].get("armature_certainty", r.params.armature_certainty)),
        "armature_ratio_min": float(ratio.min()),
        "armature_ratio_max": float(ratio.max()),
        "link_mass_error": float(np.max(np.abs(np.asarray(scales) - 1.0))) if scales else 0.0,
        "payload_error_kg": float(carried - told),
    }


def _draw_limits(rng, r: robots.Robot, spec: dict) -> None:
    """The output limits and tanks emptied on purpose (randomization 2; a stream of their own, so that every other
    field of an episode is what randomization 1 drew). Each limit is on in a part of the episodes, so that a
    campaign checks it (``run_episode``'s invariants: the torque and rate limits, λ's closed form, tanks ≥ 0)."""
    p = spec["params"]
    limits = getattr(r, "torque_limits", None)
    if limits is not None and rng.uniform() < 0.3:  # the maker's limits, or down to 30 % of them
        p["torque_limit"] = (np.asarray(limits, dtype=float) * rng.uniform(0.3, 1.0)).tolist()
    if rng.uniform() < 0.3:  # N m/s: from 5 times below libfranka's 1000 to 5 times above it
        p["torque_rate_limit"] = float(rng.uniform(200.0, 5000.0))
    if rng.uniform() < 0.15:  # tanks that the task empties within the episode: the guard works at its edge
        # down to an ε of micro-joules, below what the guard's forecast can miss (friction, the other joints'
        # coupling, a dropped cycle): a tank can then reach zero, and the deficit it leaves is booked, reported and
        # balanced within a slack of U(1, 10) mJ (overdraft_tolerance; beyond it, the energy_overdraft stop)
        p["tank_epsilon"] = float(rng.uniform(1e-6, 1e-4))
        p["tank_initial_energy"] = p["tank_epsilon"] + float(rng.uniform(0.001, 0.05))
        spec["drop_probability"] = float(rng.uniform(0.02, 0.1))
        p["overdraft_tolerance"] = float(rng.uniform(1e-3, 1e-2))


def _start_speed(r: robots.Robot, q0: np.ndarray, qd0: np.ndarray, most: float) -> np.ndarray:
    """qd0 scaled so that the start's kinetic energy is at most ``most`` J (an episode starts within E_max)."""
    T = 0.5 * qd0 @ np.asarray(r.model.mass_matrix(q0)) @ qd0
    return qd0 * np.sqrt(most / T) if T > most else qd0


@functools.lru_cache(maxsize=8)
def _robot(name: str) -> robots.Robot:
    import warnings

    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="seaic.RobotModel: lumped")
        return robots.get(name)


def params_from(spec: dict) -> seaic.ControllerParams:
    """The episode's controller parameters: the preset's, with the spec's fields."""
    p = _robot(spec["robot"]).params.copy()
    for key, value in spec["params"].items():
        if key == "tank_policy":
            value = seaic.TankPolicy.__members__[value]
        elif key == "payload":
            value = _payload(value)
        elif key == "zones":
            value = [
                seaic.Zone.half_space(z["normal"], z["point"], margin=z["margin"], frames=z.get("frames"))
                for z in value
            ]
        elif isinstance(value, list):
            value = np.asarray(value, dtype=float)
        setattr(p, key, value)
    if spec.get("contact"):
        c = dict(spec["contact"])
        c["reaction"] = seaic.ContactReaction.__members__[c["reaction"]]
        p.contact = seaic.ContactParams(**c)
    return p


#: The keys of the C++ runner's spec (seaic::for_each_spec_field, the one list of them) in a spec dict.
_RUNNER_KEYS = tuple(_core.episode_spec_fields())


def _runner(spec: dict):
    """The C++ runner's inputs for ``spec``: (robot, params, runner dict, plant model or None)."""
    r = _robot(spec["robot"])
    params = params_from(spec)
    runner = {k: spec[k] for k in _RUNNER_KEYS if k in spec}
    runner["gravity"] = bool(params.gravity_compensation)
    if "reference_poses" in runner:
        runner["reference_poses"] = np.asarray(runner["reference_poses"], dtype=float).reshape(-1, 4, 4)
    if "pushes" in runner:
        runner["pushes"] = np.asarray(runner["pushes"], dtype=float).reshape(-1, 5)
    plant, fields = plant_of(spec)
    runner.update(fields)
    return r, params, runner, plant


def run_episode(spec: dict) -> dict:
    """Runs one episode (a ``draw_spec`` dict, or one edited by hand) in C++; returns the result row (COLUMNS)."""
    r, params, runner, plant = _runner(spec)
    result = _core.run_episode(r.model, params, runner, plant)
    return {"episode": spec["episode"], **model_error_columns(spec), **result}


def replay_trace(spec: dict):
    """Runs one episode like run_episode and keeps every period: ``(row, result)``, ``result`` an
    ``ExperimentResult`` named ``episode_<id>`` whose columns are the C++ runner's trace (the plant's true q and q̇,
    the torque applied, the reference, the pushes at the tip as ``external_force``, the telemetry's energies, powers,
    scales, tanks and flags) and whose scene is the robot's, for ``seaic.viewer`` (``seaic campaign --replay ID
    --rerun FILE.rrd``). The row equals run_episode's."""
    from .harness import ExperimentResult, Scene

    r, params, runner, plant = _runner(spec)
    result, trace = _core.run_episode_trace(r.model, params, runner, plant)
    columns = {k: v for k, v in trace.items() if k not in ("reference", "torque", "tip_force")}
    columns["tau"] = trace["torque"]
    columns["external_force"] = trace["tip_force"]
    references = trace["reference"]
    columns["reference_position"] = references[:, :3, 3]
    columns["tip_position"] = np.array([r.model.forward_kinematics(q)[:3, 3] for q in trace["q"]])
    dt = float(params.period)

    def reference(t: float) -> np.ndarray:
        return references[min(len(references) - 1, max(0, int(round(t / dt))))]

    name = f"episode_{spec['episode']}"
    scene = Scene(r.model, r.urdf_path, reference, float(params.E_max), float(params.P_max))
    duration = float(spec["duration"])
    out = ExperimentResult(name, columns, [(name, 0.0, duration)], None, scene=scene)
    return {"episode": spec["episode"], **model_error_columns(spec), **result}, out


def _run_batch(ids: list[int], seed: int, robot: str, duration: float, faulty: tuple[int, ...]) -> list[dict]:
    out = []
    for i in ids:
        spec = draw_spec(i, seed, robot, duration)
        if i in faulty:
            spec["fault_power"] = 3.0 * spec["params"]["P_max"]  # test only: a broken drive
        out.append(run_episode(spec))
    return out


# ---------------------------------------------------------------------------- campaigns
@dataclass
class CampaignConfig:
    """A campaign (SI units). ``scheduler`` None: a LocalCluster of ``workers`` processes on 127.0.0.1."""

    episodes: int = 100
    seed: int = 0
    robot: str = "lwr4"
    duration: float = 10.0
    workers: int = 2
    scheduler: Optional[str] = None  #: "tcp://host:port" or "tls://host:port"
    tls_ca_file: Optional[str] = None
    tls_cert: Optional[str] = None
    tls_key: Optional[str] = None
    batch: int = 0  #: episodes per Dask task (0: about 8 tasks per worker, at most 50 episodes each)
    #: test only: episodes whose drive adds 3 P_max of power along q̇, to show that a violation is found
    faulty: tuple[int, ...] = ()


def _client(cfg: CampaignConfig):
    from dask.distributed import Client, LocalCluster

    if cfg.scheduler is None:
        cluster = LocalCluster(
            n_workers=cfg.workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
            # One thread of numpy's BLAS per worker: an episode is single-threaded C++, and idle BLAS threads
            # spinning after the draws would take the other workers' cores.
            # The workers log errors, not the warnings of a cancelled task (Ctrl-C cancels the batches running).
            env={
                "OPENBLAS_NUM_THREADS": "1",
                "OMP_NUM_THREADS": "1",
                "MKL_NUM_THREADS": "1",
                "DASK_LOGGING__DISTRIBUTED": "error",
            },
        )
        return Client(cluster), cluster
    security = None
    if cfg.tls_ca_file or cfg.tls_cert or cfg.tls_key or cfg.scheduler.startswith("tls://"):
        from distributed.security import Security

        security = Security(
            tls_ca_file=cfg.tls_ca_file,
            tls_client_cert=cfg.tls_cert,
            tls_client_key=cfg.tls_key,
            require_encryption=True,
        )
    return Client(cfg.scheduler, security=security), None


#: The randomization's version: bumped whenever draw_spec draws something else for the same (seed, episode), so
#: that a campaign folder written by an older draw is not resumed with the new one.
RANDOMIZATION = 4


def campaign_spec(cfg: CampaignConfig) -> dict:
    """What decides a campaign's episodes (not how many, nor where they run): a folder holds one such spec."""
    return {
        "randomization": RANDOMIZATION,
        "seed": int(cfg.seed),
        "robot": cfg.robot,
        "duration": float(cfg.duration),
        "inject_fault": sorted(int(i) for i in cfg.faulty),
    }


def spec_hash(spec: dict) -> str:
    """The spec's SHA-256 over its canonical JSON (sorted keys), first 16 hex digits."""
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]


#: The command-line option of each spec field (what a refusal names).
SPEC_OPTIONS = {
    "randomization": "the randomization version",
    "seed": "--seed",
    "robot": "--robot",
    "duration": "--duration",
    "inject_fault": "--inject-fault",
}

_HEADER = "# seaic campaign spec "


class CampaignMismatch(ValueError):
    """The output folder holds another campaign (``option``: what differs, e.g. ``--seed``)."""

    def __init__(self, out_dir: str, option: str, theirs: Any, ours: Any):
        self.option, self.theirs, self.ours = option, theirs, ours
        super().__init__(
            f"{out_dir} holds a campaign with {option} {_show(theirs)}, not {_show(ours)}: give another --out, "
            "the same options to resume it, or --force-new to start it over"
        )


def _show(value: Any) -> str:
    if isinstance(value, list):
        return ",".join(str(v) for v in value) if value else "(none)"
    return f"{value:g}" if isinstance(value, float) else str(value)


def stored_spec(out_dir: str) -> Optional[dict]:
    """The spec of the campaign in ``out_dir`` (from episodes.csv's first line), or None if there is none.

    @throws ValueError if episodes.csv exists with episodes but without a spec line (an older seaic wrote it).
    """
    path = os.path.join(out_dir, "episodes.csv")
    if not os.path.exists(path) or os.path.getsize(path) == 0:
        return None
    with open(path, newline="") as f:
        first = f.readline()
    if not first.startswith(_HEADER):
        raise ValueError(
            f"{path} has no campaign spec line (written by an older seaic): give another --out, or --force-new "
            "to start it over"
        )
    text, _, digest = first[len(_HEADER) :].rstrip("\n").rpartition(" sha256=")
    spec = json.loads(text)
    if spec_hash(spec) != digest:
        raise ValueError(f"{path}: the spec line's hash does not match its spec (the file was edited)")
    return spec


def check_spec(cfg: CampaignConfig, out_dir: str) -> None:
    """@throws CampaignMismatch if ``out_dir`` holds a campaign of another spec (the first differing option)."""
    stored = stored_spec(out_dir)
    if stored is None:
        return
    ours = campaign_spec(cfg)
    for key in ours.keys() | stored.keys():
        if stored.get(key) != ours.get(key):
            raise CampaignMismatch(out_dir, SPEC_OPTIONS.get(key, key), stored.get(key), ours.get(key))


def config_from(spec: dict, **kwargs: Any) -> CampaignConfig:
    """A CampaignConfig of the stored ``spec`` (the rest from ``kwargs``)."""
    if spec.get("randomization") != RANDOMIZATION:
        raise ValueError(
            f"the campaign was drawn by randomization {spec.get('randomization')}, this seaic draws {RANDOMIZATION}"
        )
    return CampaignConfig(
        seed=spec["seed"],
        robot=spec["robot"],
        duration=spec["duration"],
        faulty=tuple(spec["inject_fault"]),
        **kwargs,
    )


def _data_lines(f) -> Iterable[str]:
    return (line for line in f if not line.startswith("#"))


def done_ids(path: str) -> set[int]:
    """The episode ids already in an episodes.csv (a campaign resumes after them)."""
    if not os.path.exists(path):
        return set()
    with open(path, newline="") as f:
        return {int(row["episode"]) for row in csv.DictReader(_data_lines(f)) if _complete(row)}


def _complete(row: dict) -> bool:
    return all(row.get(k) is not None for k in COLUMNS) and bool(row.get("episode"))


def _drop_partial_line(path: str) -> None:
    """A campaign killed while it wrote a row leaves a line without its end: it is cut off (the row reruns)."""
    with open(path, "rb+") as f:
        data = f.read()
        if data and not data.endswith(b"\n"):
            f.truncate(data.rfind(b"\n") + 1)


def _validate(cfg: CampaignConfig) -> None:
    if cfg.episodes < 1:
        raise ValueError(f"episodes: must be >= 1 (got {cfg.episodes})")
    if cfg.robot not in robots.names():
        raise ValueError(f"robot: '{cfg.robot}' is not one of {', '.join(robots.names())}")
    if cfg.seed < 0:
        raise ValueError(f"seed: must be >= 0 (got {cfg.seed})")
    if not (np.isfinite(cfg.duration) and cfg.duration > 0):
        raise ValueError(f"duration: must be finite and > 0 s (got {cfg.duration})")
    if cfg.scheduler is None and cfg.workers < 1:
        raise ValueError(f"workers: must be >= 1 (got {cfg.workers})")
    if cfg.batch < 0:
        raise ValueError(f"batch: must be >= 0 (0: automatic; got {cfg.batch})")
    for i in cfg.faulty:  # an id beyond `episodes` takes effect when the campaign is extended to it
        if i < 0:
            raise ValueError(f"faulty: episode ids are >= 0 (got {i})")
    if cfg.scheduler is not None and not re.fullmatch(r"(tcp|tls)://[^\s/:]+:\d+", cfg.scheduler):
        raise ValueError(f"scheduler: '{cfg.scheduler}' is not tcp://HOST:PORT or tls://HOST:PORT")


def run_campaign(
    config: CampaignConfig,
    out_dir: str,
    progress: Optional[Callable[[int, int], None]] = None,
    force_new: bool = False,
) -> dict:
    """Runs the campaign into ``out_dir`` (episodes.csv, summary.json); returns the summary.

    A folder holds one campaign spec (``campaign_spec``: seed, robot, duration, injected faults, randomization
    version; written with its hash on episodes.csv's first line and in summary.json): the campaign resumes after
    the episodes already there, or, with ``force_new``, starts over.

    @throws ValueError for a bad configuration; CampaignMismatch if ``out_dir`` holds another spec (nothing is
    run). KeyboardInterrupt is passed on after summary.json describes the episodes finished by then
    (``"interrupted": true``).
    """
    cfg = dataclasses.replace(config)
    _validate(cfg)
    os.makedirs(out_dir, exist_ok=True)
    path = os.path.join(out_dir, "episodes.csv")
    if force_new:
        for name in ("episodes.csv", "summary.json"):
            with contextlib.suppress(FileNotFoundError):
                os.remove(os.path.join(out_dir, name))
    check_spec(cfg, out_dir)
    spec = campaign_spec(cfg)
    new = not os.path.exists(path) or os.path.getsize(path) == 0
    if not new:
        _drop_partial_line(path)
    skip = done_ids(path)
    todo = [i for i in range(cfg.episodes) if i not in skip]
    workers = cfg.workers if cfg.scheduler is None else 1
    size = cfg.batch or max(1, min(50, len(todo) // max(1, 8 * workers) or 1))
    batches = [todo[i : i + size] for i in range(0, len(todo), size)]
    t0 = time.perf_counter()
    interrupted = False
    with open(path, "a", newline="") as f:
        if new:
            f.write(f"{_HEADER}{json.dumps(spec, sort_keys=True)} sha256={spec_hash(spec)}\n")
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            writer.writeheader()
        f.flush()
        try:
            if batches:
                _stream(cfg, batches, writer, f, progress, len(skip))
        except KeyboardInterrupt:
            interrupted = True
    wall = time.perf_counter() - t0
    _drop_partial_line(path)
    summary = summarize(path, cfg, wall, len(done_ids(path) - skip))
    summary["interrupted"] = interrupted
    with open(os.path.join(out_dir, "summary.json"), "w") as g:
        json.dump(summary, g, indent=2)
    if interrupted:
        raise KeyboardInterrupt
    return summary


def _stream(cfg, batches, writer, f, progress, already: int) -> None:
    from dask.distributed import as_completed

    client, cluster = _client(cfg)
    futures: list = []
    try:
        futures = [
            client.submit(_run_batch, b, cfg.seed, cfg.robot, cfg.duration, tuple(cfg.faulty), pure=False)
            for b in batches
        ]
        done = already
        for future in as_completed(futures):
            rows = future.result()
            with deferred_interrupt():  # a batch's rows are written whole: Ctrl-C waits for the flush
                for row in rows:
                    writer.writerow({k: row[k] for k in COLUMNS})
                    done += 1
                f.flush()
            if progress is not None:
                progress(done, cfg.episodes)
    except BaseException:
        # Interrupted (or failed): the unfinished batches are cancelled and the cluster goes quietly; what
        # Dask logs while its workers are torn down mid-task says nothing about the episodes written.
        logging.getLogger("distributed").disabled = True
        with contextlib.suppress(Exception):
            client.cancel(futures)
        raise
    finally:
        if cluster is not None:
            # The local workers leave before the scheduler closes (otherwise a worker's heartbeat can meet a
            # closed scheduler and log a traceback at the end of a successful campaign).
            try:
                client.retire_workers(close_workers=True)
            except Exception:  # noqa: BLE001 - best effort at shutdown: the results are already written
                pass
        # The scheduler's "connection closed" note at shutdown is not news.
        logging.getLogger("distributed.core").setLevel(logging.WARNING)
        client.close()
        if cluster is not None:
            cluster.close()


def _rows(path: str) -> list[dict]:
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(_data_lines(f)) if _complete(r)]
    for r in rows:
        for k in COLUMNS:
            if k in ("what", "first_fault"):
                continue
            if k in ("violated", "stop_judged"):
                r[k] = r[k] == "True"
            else:
                r[k] = float(r[k]) if r[k] != "" else float("nan")  # "": a safety function that was off
    return rows


def replay_command(cfg: CampaignConfig, episode: int) -> str:
    return f"seaic campaign --replay {episode} --seed {cfg.seed} --robot {cfg.robot} --duration {cfg.duration!r}" + (
        f" --inject-fault {episode}" if episode in cfg.faulty else ""
    )


def summarize(path: str, cfg: CampaignConfig, wall: float, ran: int) -> dict:
    """The invariant maxima over every episode in episodes.csv, the worst ones, and the violations."""
    rows = [r for r in _rows(path) if int(r["episode"]) < cfg.episodes]
    steps = sum(r["steps"] for r in rows)

    def worst(key: str, lowest: bool = False) -> Optional[dict]:
        defined = [x for x in rows if not np.isnan(x[key])]  # NaN: the function was off in that episode
        if not defined:
            return None
        r = (min if lowest else max)(defined, key=lambda x: x[key])
        return {"value": r[key], "episode": int(r["episode"]), "replay": replay_command(cfg, int(r["episode"]))}

    violations = [r for r in rows if r["violated"]]
    spec = campaign_spec(cfg)
    return {
        "spec": spec,
        "spec_hash": spec_hash(spec),
        "episodes": len(rows),
        "seed": cfg.seed,
        "robot": cfg.robot,
        "duration_s": cfg.duration,
        "steps": int(steps),
        "ran_now": ran,
        "wall_time_s": wall,
        "episodes_per_min": 60.0 * ran / wall if wall > 0 else None,
        "steps_per_s": (steps * ran / max(1, len(rows))) / wall if wall > 0 else None,
        "max_energy_over": worst("energy_over"),
        "max_power_over": worst("power_over"),
        "max_injected_above_W": worst("injected_above_W"),
        "max_rate_held_excess_W": worst("rate_held_excess_W"),
        "lowest_tank_J": worst("lowest_tank_J", lowest=True),
        "max_balance_error_J": worst("balance_error_J"),
        "max_deficit_J": worst("deficit_J"),
        "max_joint_limit_excess_rad": worst("joint_limit_excess_rad"),
        "max_zone_excess_m": worst("zone_excess_m"),
        "max_speed_excess_m_per_s": worst("speed_excess_m_per_s"),
        "safety_function_episodes": {
            k: sum(1 for r in rows if not np.isnan(r[k]))
            for k in ("joint_limit_excess_rad", "zone_excess_m", "speed_excess_m_per_s")
        },
        "faults": int(sum(r["faults"] for r in rows)),
        "contact_steps": int(sum(r["contact_steps"] for r in rows)),
        "violations": len(violations),
        "violated_episodes": [
            {
                "episode": int(r["episode"]),
                "what": r["what"],
                "at_s": r["first_violation_s"],
                "replay": replay_command(cfg, int(r["episode"])),
            }
            for r in violations[:20]
        ],
    }


def report(summary: dict) -> str:
    """summary.json as text."""
    s = summary
    if not s["episodes"]:
        return f"no episode finished yet (seed {s['seed']}, {s['robot']}, {s['duration_s']:g} s)"
    lines = [
        f"{s['episodes']} episodes x {s['duration_s']:g} s on {s['robot']} (seed {s['seed']}), {s['steps']:.3g} steps",
        f"  max (E_tot - E_max)/E_max   {s['max_energy_over']['value']:.3g}"
        f"   (episode {s['max_energy_over']['episode']})",
        f"  max (P - P_max)/P_max       {s['max_power_over']['value']:.3g}"
        f"   (episode {s['max_power_over']['episode']})",
        f"  max power while T >= E_max  {s['max_injected_above_W']['value']:.3g} W",
        f"  while the rate limit held   {s['max_rate_held_excess_W']['value']:.3g} W above the limits"
        f" (episode {s['max_rate_held_excess_W']['episode']}; the rate limit has priority)",
        f"  lowest tank                 {s['lowest_tank_J']['value']:.3g} J (episode {s['lowest_tank_J']['episode']})",
        f"  max tank balance error      {s['max_balance_error_J']['value']:.3g} J",
        f"  max tank deficit            {s['max_deficit_J']['value']:.3g} J",
        f"  fault steps {s['faults']}, steps in contact {s['contact_steps']}",
    ]
    if s["ran_now"]:
        lines.append(
            f"  ran {s['ran_now']} episodes in {s['wall_time_s']:.1f} s ({s['episodes_per_min']:.0f} episodes/min, "
            f"{s['steps_per_s']:.3g} steps/s)"
        )
    if s["violations"]:
        lines.append(f"VIOLATIONS: {s['violations']} episodes, e.g.")
        for v in s["violated_episodes"][:5]:
            lines.append(f"  episode {v['episode']}: {v['what']} at {v['at_s']:.3f} s; replay: {v['replay']}")
    else:
        lines.append(f"no violation; the worst episode replays with: {s['max_energy_over']['replay']}")
    return "\n".join(lines)


def ids(text: Iterable[str]) -> tuple[int, ...]:
    return tuple(int(v) for v in text)
