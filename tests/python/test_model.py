"""The Python RobotModel: the package's robot, the identified gravity reference, and bad input."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest

import seaic


def test_lwr4_ships_with_the_package(model):
    assert os.path.isfile(seaic.LWR4_URDF)
    assert model.dof == 7
    assert model.base_link == "lwr_base_link" and model.tip_link == "lwr_7_link"
    M = model.mass_matrix([0.1] * 7)
    assert M.shape == (7, 7) and np.allclose(M, M.T) and np.linalg.eigvalsh(M).min() > 0


# Identified gravity torques (Jubien, Gautier, Janot 2014, "S4"): the CAD inertials of the URDF give
# about 10 % less; parameters.md states 10-15 %. Torques below 1 N·m are compared in absolute terms.
S4 = [
    (np.deg2rad([0, 90, 0, 0, 0, 0, 0]), {1: -46.91, 3: 13.85, 5: -0.41}),
    (np.deg2rad([0, 0, 0, 90, 0, 0, 0]), {3: -13.85}),
    (np.deg2rad([30, 60, -40, -70, 50, 60, 20]), {1: -37.16, 2: -7.28, 3: 9.24}),
]


@pytest.mark.parametrize("q, reference", S4)
def test_gravity_torques_against_identified_model(model, q, reference):
    G = model.gravity_torques(q)
    for joint, tau in reference.items():
        if abs(tau) >= 1.0:
            assert G[joint] == pytest.approx(tau, rel=0.15), (joint, G[joint], tau)
            assert np.sign(G[joint]) == np.sign(tau)
        else:
            assert abs(G[joint] - tau) < 0.5, (joint, G[joint], tau)


def test_gravity_torques_against_cad_figures(model):
    # parameters.md: "The S2 CAD values give -42.44 / 12.18 / -0.02 in the first row".
    G = model.gravity_torques(np.deg2rad([0, 90, 0, 0, 0, 0, 0]))
    assert G[[1, 3, 5]] == pytest.approx([-42.44, 12.18, -0.02], abs=0.01)


def test_array_likes_are_accepted_and_outputs_are_float64_arrays(model):
    # Inputs are viewed in place as Eigen maps (a copy only for non-float64 or non-contiguous input);
    # outputs are numpy float64 arrays of the right shapes.
    q = np.linspace(-0.5, 0.5, 7)
    assert model.forward_kinematics(q).shape == (4, 4)
    assert model.jacobian(tuple(q)).shape == (6, 7)
    assert model.gravity_torques(q.astype(np.float32)).dtype == np.float64
    assert model.coriolis_torques(q, np.zeros(7)) == pytest.approx(np.zeros(7), abs=1e-14)


@pytest.mark.parametrize("method", ["forward_kinematics", "jacobian", "mass_matrix", "gravity_torques"])
def test_wrong_size_names_expected_and_given(model, method):
    with pytest.raises(ValueError, match=r"q: expected size 7, got size 3") as info:
        getattr(model, method)([0.0, 0.0, 0.0])
    assert info.value.parameter == "q"
    with pytest.raises(ValueError, match=r"expected size 7, got shape \(7, 1\)"):
        getattr(model, method)(np.zeros((7, 1)))


def test_wrong_size_qd(model):
    with pytest.raises(ValueError, match=r"qd: expected size 7, got size 8"):
        model.coriolis_torques(np.zeros(7), np.zeros(8))


def test_nan_input_rejected(model):
    with pytest.raises(ValueError, match="q: contains NaN"):
        model.mass_matrix([0, 0, np.nan, 0, 0, 0, 0])


# ---------------------------------------------------------------- bad robot descriptions
@pytest.fixture(scope="module")
def xml():
    with open(seaic.LWR4_URDF) as f:
        return f.read()


def _load(text, base="lwr_base_link", tip="lwr_7_link"):
    return seaic.RobotModel.from_urdf_string(text, base, tip)


def _sub(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="/no/such/robot.urdf"):
        seaic.RobotModel.from_urdf_file("/no/such/robot.urdf", "a", "b")


def test_malformed_xml(xml):
    with pytest.raises(seaic.ModelError, match="not well-formed XML .*line"):
        _load(xml[: len(xml) // 2])


def test_unknown_links(xml):
    with pytest.raises(ValueError, match="unknown base link 'world'"):
        _load(xml, base="world")
    with pytest.raises(ValueError, match="unknown tip link 'tool0'"):
        _load(xml, tip="tool0")


def test_tip_not_below_base(xml):
    with pytest.raises(ValueError, match="'lwr_1_link' is not below base link 'lwr_4_link'"):
        _load(xml, base="lwr_4_link", tip="lwr_1_link")


@pytest.mark.parametrize("joint_type", ["floating", "planar"])
def test_unsupported_joint_type(xml, joint_type):
    bad = _sub(xml, '<joint name="lwr_a4_joint" type="revolute">', f'<joint name="lwr_a4_joint" type="{joint_type}">')
    with pytest.raises(ValueError, match=f"lwr_a4_joint.*{joint_type}"):
        _load(bad)


def test_link_without_inertial_is_massless_and_fine_while_M_is_positive_definite(xml):
    bad = re.sub(r'(<link name="lwr_6_link">\s*)<inertial>.*?</inertial>', r"\1", xml, count=1, flags=re.S)
    m = _load(bad)
    assert np.all(np.linalg.eigvalsh(m.mass_matrix(np.zeros(7))) > 0)


def test_negative_mass(xml):
    with pytest.raises(ValueError, match="link 'lwr_6_link': mass -1.5 kg is negative"):
        _load(_sub(xml, '<mass value="1.49302"/>', '<mass value="-1.5"/>'))


def test_inertia_not_positive_definite(xml):
    with pytest.raises(ValueError, match="lwr_6_link.*not positive semidefinite"):
        _load(_sub(xml, 'iyy="0.0029983"', 'iyy="-0.0029983"'))


def test_inertia_breaks_triangle_inequality(xml):
    with pytest.raises(ValueError, match="lwr_6_link.*triangle inequality"):
        _load(_sub(xml, 'izz="0.0032363"', 'izz="0.05"'))


@pytest.mark.parametrize(
    "old, new, where",
    [
        ('<mass value="1.49302"/>', '<mass value="nan"/>', "link 'lwr_6_link': <mass value=\"nan\">"),
        ('ixx="0.0029854"', 'ixx="inf"', "link 'lwr_6_link': <inertia ixx=\"inf\">"),
        (
            '<origin xyz="0 0 0.078" rpy="0 0 0"/>',
            '<origin xyz="0 0 NaN" rpy="0 0 0"/>',
            "joint 'lwr_a6_joint': <origin xyz=\"0 0 NaN\">",
        ),
        (
            '<limit lower="-2.96706" upper="2.96706" velocity="3.21141" effort="38"/>',
            '<limit lower="-2.96706" upper="2.96706" velocity="3.21141" effort="-inf"/>',
            "joint 'lwr_a6_joint': <limit effort",
        ),
    ],
)
def test_non_finite_values(xml, old, new, where):
    with pytest.raises(seaic.ModelError, match="finite") as info:
        _load(_sub(xml, old, new))
    assert where in str(info.value)


def test_lower_limit_above_upper(xml):
    bad = _sub(
        xml,
        '<limit lower="-2.96706" upper="2.96706" velocity="3.56047"',
        '<limit lower="0.5" upper="-0.5" velocity="3.56047"',
    )
    with pytest.raises(ValueError, match="joint 'lwr_a4_joint': lower limit 0.5 > upper limit -0.5"):
        _load(bad)
