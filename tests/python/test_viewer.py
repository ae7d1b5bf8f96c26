"""Looking at runs (seaic.viewer): a run recorded for Rerun and read back with Rerun's own dataframe API (its local
server and catalog client), a campaign episode replayed into a recording, the telemetry exported as MCAP and read
back with the mcap reader, the arm drawn from meshes, shapes or, where the URDF has no geometry, capsules, and
seaic view's command. The values are checked against the run's CSV and the model's forward kinematics."""

from __future__ import annotations

import importlib.util
import json
import math
import os
import warnings

import numpy as np
import pytest

from seaic.__main__ import main

pytestmark = pytest.mark.skipif(
    importlib.util.find_spec("rerun") is None or importlib.util.find_spec("mcap") is None,
    reason="rerun-sdk or mcap is missing",
)


def _read(path: str, contents: str):
    """The recording's rows for ``contents`` on the sim_time timeline, as a pandas frame (Rerun's dataframe API)."""
    import rerun as rr

    with rr.server.Server(datasets={"run": [path]}) as server:
        dataset = rr.catalog.CatalogClient(server.url()).get_dataset("run")
        entities = set(dataset.schema().entity_paths())
        frame = dataset.filter_contents(contents).reader(index="sim_time").to_pandas()
    return frame, entities


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert main(["run", "comanipulation", "--duration", "2", "--out", str(out), "--rerun", str(out / "x.rrd")]) == 0
    return out


def _csv(run_dir) -> dict[str, np.ndarray]:
    from seaic.viewer import columns_from_csv

    return columns_from_csv(str(run_dir / "comanipulation.csv"))


def test_a_run_recorded_for_rerun_reads_back_with_its_joints_frames_and_energy(run_dir):
    import seaic

    csv = _csv(run_dir)
    joints, entities = _read(str(run_dir / "x.rrd"), "/comanipulation/joints/**")
    names = seaic.lwr4().joint_names
    assert len(joints) == 2000
    for name in names:  # each joint's transform at every step, from the recorded q
        column = f"/comanipulation/joints/{name}:Transform3D:quaternion"
        assert column in joints and joints[column].notna().all(), column
    frames, _ = _read(str(run_dir / "x.rrd"), "/comanipulation/world/**")
    for frame in ("tcp", "reference"):
        column = f"/comanipulation/world/{frame}:Transform3D:translation"
        assert frames[column].notna().sum() == 2000, column
    tcp = np.stack([np.asarray(v[0], dtype=float) for v in frames["/comanipulation/world/tcp:Transform3D:translation"]])
    assert np.max(np.abs(tcp - csv["tip_position"])) < 1e-5  # forward kinematics of q is the recorded TCP (float32)
    ref = np.stack(
        [np.asarray(v[0], dtype=float) for v in frames["/comanipulation/world/reference:Transform3D:translation"]]
    )
    assert np.max(np.abs(ref - csv["reference_position"])) < 1e-5
    energy, _ = _read(str(run_dir / "x.rrd"), "/comanipulation/series/energy/**")
    total = np.array([v[0] for v in energy["/comanipulation/series/energy/total_energy:Scalars:scalars"]])
    assert len(total) == 2000 and np.allclose(total, csv["total_energy"], rtol=1e-8, atol=1e-12)
    e_max = np.array([v[0] for v in energy["/comanipulation/series/energy/E_max:Scalars:scalars"]])
    assert np.all(e_max == 1.0)
    for series in ("power/P_max", "scales/energy_scale", "scales/damping_scale", "tanks/tank_energy/6", "status/fault"):
        assert f"/comanipulation/series/{series}" in entities, series
    assert any(e.startswith("/comanipulation/arm/") and "visual_geometries" in e for e in entities)  # the URDF's shapes
    assert "/comanipulation/world/forces/hand_force" in entities
    assert "/comanipulation/world/forces/estimated_force" in entities  # the observer's, from the external wrench
    hand, _ = _read(str(run_dir / "x.rrd"), "/comanipulation/world/hand")
    held = hand["/comanipulation/world/hand:Points3D:positions"].notna()
    assert held.sum() == np.sum(csv["part"] == 2)  # the hand's grasp point in part 3 only, where it holds the tool


def test_the_telemetry_as_mcap_has_a_channel_per_group_and_the_csvs_energy(run_dir):
    from mcap.reader import make_reader

    from seaic.viewer import GROUPS

    assert main(["export-mcap", str(run_dir)]) == 0
    csv = _csv(run_dir)
    messages: dict[str, list[dict]] = {}
    with open(run_dir / "telemetry.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None
        topics = {c.topic for c in summary.channels.values()}
        for schema, channel, message in reader.iter_messages():
            assert schema is not None and schema.encoding == "jsonschema" and channel.message_encoding == "json"
            row = json.loads(message.data)
            assert set(row) <= set(json.loads(schema.data)["properties"])  # every field described
            messages.setdefault(channel.topic, []).append(row)
    assert topics == {f"/comanipulation/{g}" for g in GROUPS}  # this run records something of every group
    energy = messages["/comanipulation/energy"]
    assert len(energy) == 2000
    assert np.array_equal([m["total_energy"] for m in energy], csv["total_energy"])
    assert np.array_equal([m["time"] for m in energy], csv["time"])
    q = np.array([m["q"] for m in messages["/comanipulation/joints"]])
    assert np.array_equal(q, csv["q"])
    with pytest.raises(SystemExit):  # a folder without a run is refused by name
        main(["export-mcap", str(run_dir / "no-such-run")])


def test_a_campaign_episode_replays_into_a_recording(tmp_path, capsys):
    from seaic import campaign

    path = tmp_path / "episode.rrd"
    status = main(["campaign", "--replay", "3", "--seed", "0", "--duration", "2", "--rerun", str(path)])
    row = json.loads(capsys.readouterr().out)
    assert status == (1 if row["violated"] else 0)
    expected = campaign.run_episode(campaign.draw_spec(3, 0, "lwr4", 2.0))
    for key, value in expected.items():  # the traced run is the campaign's own episode
        same = (isinstance(value, float) and math.isnan(value) and row[key] is None) or row[key] == value
        assert same or (isinstance(value, float) and math.isnan(value) and math.isnan(row[key])), key
    energy, entities = _read(str(path), "/episode_3/series/energy/**")
    assert len(energy) == 2000
    joints, _ = _read(str(path), "/episode_3/joints/**")
    assert len(joints) == 2000 and any(e.startswith("/episode_3/world/tcp") for e in entities)
    with pytest.raises(SystemExit):
        main(["campaign", "--episodes", "2", "--rerun", str(path)])  # --rerun goes with --replay


def test_links_without_geometry_are_drawn_as_capsules_and_meshes_are_found(tmp_path):
    """seaic's Panda URDF carries no geometry: each link is a capsule to its next joint. PyBullet's Panda has
    package:// meshes: they are found next to the file, as PyBullet finds them."""
    import pybullet_data

    from seaic import robots
    from seaic.harness import ExperimentResult, Scene
    from seaic.viewer import rerun_log

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ours = robots.get("panda")
        theirs = robots.from_urdf(
            os.path.join(pybullet_data.getDataPath(), "franka_panda", "panda.urdf"), "panda_link0", "panda_link8"
        )
    results = []
    for name, robot in (("ours", ours), ("theirs", theirs)):
        t = np.arange(10) * 1e-3
        columns = {"time": t, "q": np.tile(robot.q0, (10, 1)), "total_energy": np.zeros(10)}
        scene = Scene(robot.model, robot.urdf_path, None, 1.0, 2.0)
        results.append(ExperimentResult(name, columns, [(name, 0.0, 0.01)], None, scene=scene))
    path = tmp_path / "arms.rrd"
    assert rerun_log.record(results, str(path)) == 2
    _, entities = _read(str(path), "/**")
    sticks = [e for e in entities if e.startswith("/ours/sticks/")]
    assert len(sticks) >= 7  # a capsule per link that leads to a joint
    meshes = [e for e in entities if e.startswith("/theirs/arm/") and "visual_geometries" in e]
    assert len(meshes) >= 8 and not any(e.startswith("/theirs/sticks/") for e in entities)
    with pytest.raises(ValueError, match="path"):
        rerun_log.record(results)


def test_seaic_view_opens_the_newest_recording_of_a_run(run_dir, monkeypatch, capsys, tmp_path):
    import seaic.__main__ as cli

    called = []
    monkeypatch.setattr(cli.subprocess, "call", lambda command: called.append(command) or 0)
    assert main(["view", str(run_dir), "--screenshot", str(tmp_path / "s.png")]) == 0
    command = called[-1]
    assert command[1:4] == ["-m", "rerun", str(run_dir / "x.rrd")] and "--screenshot-to" in command
    with pytest.raises(SystemExit):
        main(["view", str(tmp_path)])  # no .rrd there
    assert "no .rrd" in capsys.readouterr().err
