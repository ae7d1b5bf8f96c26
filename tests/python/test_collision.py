"""The ISO/TS 15066 collision bench (issue 12) on the LWR 4+ with its drives: limits from the body region keep
every contact within the permissible forces; the same gains with the limits off do not."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("pybullet")

from seaic import collision, iso15066  # noqa: E402


@pytest.fixture(scope="module")
def bench():
    return collision.run_collisions(["chest", "hand", "face"])


@pytest.mark.parametrize("region", ["chest", "hand"])
def test_limits_from_the_region_keep_the_contact_within_the_permissible_forces(bench, region):
    r = iso15066.region(region)
    for case in ("limits_link_only", "limits_with_armature"):
        s = bench[region][case].summary
        assert s["contact"] and s["faults"] == 0, s
        assert s["within_limits"], s
        # The derivation's own bounds: the transient force within √(2 k E_max), the clamping within √(2 K E_max).
        assert s["peak_force_N"] <= iso15066.contact_force(r, s["E_max_J"])
        assert s["quasi_static_force_N"] <= np.sqrt(2 * 1000.0 * s["E_max_J"])
        assert s["transferred_energy_J"] <= s["E_max_J"]
    off = bench[region]["limits_off"].summary
    assert off["contact"] and not off["within_limits"]
    assert off["quasi_static_force_N"] > off["permissible_quasi_static_N"]  # the plain spring clamps at K e
    links, both = bench[region]["limits_link_only"].summary, bench[region]["limits_with_armature"].summary
    print(
        f"[collision/{region}] peak / clamping force, N: limits off {off['peak_force_N']:.0f} / "
        f"{off['quasi_static_force_N']:.0f}; link-only {links['peak_force_N']:.1f} / "
        f"{links['quasi_static_force_N']:.1f}; with armature {both['peak_force_N']:.1f} / "
        f"{both['quasi_static_force_N']:.1f} (permissible {off['permissible_transient_N']:.0f} / "
        f"{off['permissible_quasi_static_N']:.0f})"
    )


def test_the_face_is_hit_too_hard_without_limits_and_not_touched_with_them(bench):
    """The face admits no transient contact (F_t = F_qs = 65 N): at 0.5 m/s the plain impedance controller hits
    it with about twice that; the face's E_max (14 mJ) keeps the tool from reaching it at all."""
    s = bench["face"]["limits_off"].summary
    assert s["peak_force_N"] > s["permissible_transient_N"]
    for case in ("limits_link_only", "limits_with_armature"):
        assert not bench["face"][case].summary["contact"]


def test_the_link_only_model_underestimates_the_arms_energy(bench):
    """The paper's link-only kinetic energy misses the drives: at contact the arm's true energy (PyBullet's M,
    drives included) is many times what that controller sees; with the armature the controller sees more."""
    for region in ("chest", "hand"):
        links = bench[region]["limits_link_only"].summary
        both = bench[region]["limits_with_armature"].summary
        assert links["arm_kinetic_energy_at_contact_J"] > 3 * links["controller_kinetic_energy_at_contact_J"]
        ratio_links = links["controller_kinetic_energy_at_contact_J"] / links["arm_kinetic_energy_at_contact_J"]
        ratio_both = both["controller_kinetic_energy_at_contact_J"] / both["arm_kinetic_energy_at_contact_J"]
        assert ratio_both > 1.5 * ratio_links


def test_cli_collision_writes_its_outputs(tmp_path):
    out = tmp_path / "c"
    proc = subprocess.run(
        [sys.executable, "-m", "seaic", "run", "collision", "--body-region", "hand", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    names = {p.name for p in out.iterdir() if not p.name.startswith(".")}
    assert names == {f"collision_hand_{c}.csv" for c in collision.CASES} | {"collision_hand.png", "summary.json"}
    s = json.loads((out / "summary.json").read_text())
    entry = s["collision"]["hand"]["limits_with_armature"]
    for key in (
        "peak_force_N",
        "quasi_static_force_N",
        "transferred_energy_J",
        "permissible_transient_N",
        "permissible_quasi_static_N",
        "within_limits",
    ):
        assert key in entry
    assert entry["within_limits"] and not s["collision"]["hand"]["limits_off"]["within_limits"]
    bad = subprocess.run(
        [sys.executable, "-m", "seaic", "run", "collision", "--body-region", "elbow", "--out", str(tmp_path / "x")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "elbow" in bad.stderr
