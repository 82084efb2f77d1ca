"""Robot models: HURON against huron.md, the sagittal model against the 3D one, Talos, loaders."""

import numpy as np
import pinocchio as pin
import pytest

import robots
from robots import FootDescription, RobotDescription, SoleRectangle, load_robot
from robots.huron import urdf as huron_urdf
from robots.sagittal import THESIS_LINKS, links_from_3d, sagittal_robot
from robots.urdf_tools import replace_collision


def test_huron_mass_and_dofs(huron):
    assert huron.nq == 19 and huron.nv == 18 and huron.na == 12
    assert huron.mass == pytest.approx(37.1373, abs=1e-3)


def test_huron_joint_positions_match_huron_md(huron):
    data = huron.model.createData()
    q = pin.neutral(huron.model)
    pin.forwardKinematics(huron.model, data, q)
    expected = {  # huron.md, pelvis frame, left leg
        "hip_yaw": (0, 0.0775, -0.14512), "hip_roll": (0, 0.0775, -0.14512),
        "hip_pitch": (0, 0.0775, -0.16162), "knee": (0, 0.0775, -0.65790),
        "ankle_pitch": (0, 0.0775, -1.02790), "ankle_roll": (0, 0.0775, -1.02790),
    }
    for joint, pos in expected.items():
        for side, sign in (("l", 1), ("r", -1)):
            got = data.oMi[huron.model.getJointId(f"{side}_{joint}")].translation
            assert np.allclose(got, [pos[0], sign * pos[1], pos[2]], atol=1e-9), (side, joint)


def test_huron_com_and_sole_geometry(huron):
    q = huron.nominal_configuration()
    data = huron.model.createData()
    com = pin.centerOfMass(huron.model, data, q)
    pin.framesForwardKinematics(huron.model, data, q)
    ankle = data.oMf[huron.frame_id("l_ankle_ft")].translation
    assert com[2] == pytest.approx(0.6377, abs=5e-4)  # straight legs: 0.6377 m above the sole
    assert com[0] - ankle[0] == pytest.approx(0.006, abs=5e-4)  # 6 mm in front of the ankle
    assert ankle[2] == pytest.approx(0.0983, abs=1e-9)
    corners = np.array([data.oMf[huron.frame_id(f)].translation for f in huron.corner_frames("left")])
    assert np.ptp(corners[:, 0]) == pytest.approx(0.222)
    assert np.ptp(corners[:, 1]) == pytest.approx(0.082)
    assert corners[:, 0].max() - ankle[0] == pytest.approx(0.172)
    assert np.allclose(corners[:, 2], 0.0, atol=1e-12)


def test_huron_limits_and_bent_knee_stance():
    bent = robots.load("huron", bent_knees=True, effort_limits={"l_knee": 42.0})
    q = bent.nominal_configuration()
    # huron.md quotes 1.0627 m; its own link lengths give 0.0983 + 0.37 cos 0.4365 + 0.49628 cos 0.3207
    # + 0.16162 = 1.0662 m. The 3.5 mm gap is in the quoted figure, not in the model.
    assert q[2] == pytest.approx(1.0662, abs=1e-4)
    assert q[2] == pytest.approx(1.0627, abs=4e-3)
    assert bent.effort_limit[bent.joint_index("l_knee")] == 42.0
    model = bent.model
    jid = model.getJointId("l_hip_roll")
    assert model.lowerPositionLimit[model.joints[jid].idx_q] == pytest.approx(-0.01)
    jid = model.getJointId("r_hip_roll")
    assert model.upperPositionLimit[model.joints[jid].idx_q] == pytest.approx(0.01)


def test_committed_urdf_matches_generator():
    with open(huron_urdf.URDF_PATH) as f:
        assert f.read() == huron_urdf.urdf_text()


def test_talos_legs(talos):
    assert talos.nq == 19 and talos.na == 12
    assert talos.mass == pytest.approx(48.7, abs=0.1)
    q = talos.nominal_configuration()
    data = talos.model.createData()
    pin.framesForwardKinematics(talos.model, data, q)
    assert data.oMf[talos.frame_id("left_sole_link")].translation[2] == pytest.approx(0.0, abs=1e-9)


def test_talos_soles_collide_as_the_rectangle_the_controller_is_given(talos):
    """The ankle's warped collision mesh is replaced by a box whose underside is the sole rectangle
    (robots/talos.py): its bottom corners in the sole frame are the rectangle's corners."""
    geometry = pin.buildGeomFromUrdf(talos.model, talos.description.urdf, pin.COLLISION)
    data = talos.model.createData()
    pin.framesForwardKinematics(talos.model, data, talos.nominal_configuration())
    for side, foot in talos.description.feet.items():
        (box,) = [g for g in geometry.geometryObjects if talos.model.frames[g.parentFrame].name == foot.ft_frame]
        half = box.geometry.halfSide
        bottom = [box.placement.act(np.array([sx * half[0], sy * half[1], -half[2]])) for sx, sy in
                  ((1, 1), (1, -1), (-1, -1), (-1, 1))]
        sole_in_ankle = data.oMf[talos.frame_id(foot.ft_frame)].actInv(data.oMf[talos.frame_id(foot.sole_frame)])
        corners = np.array([sole_in_ankle.actInv(c) for c in bottom])
        np.testing.assert_allclose(corners, foot.sole.corners(), atol=1e-9, err_msg=side)


def _sagittal_to_3d(huron, theta):
    """3D configuration with both feet at their nominal placement and both legs at sagittal angles."""
    model = huron.model
    data = model.createData()
    q = pin.neutral(model)
    for side in "lr":
        for joint, angle in zip(("ankle_pitch", "knee", "hip_pitch"), theta):
            q[model.joints[model.getJointId(f"{side}_{joint}")].idx_q] = -angle
    pin.framesForwardKinematics(model, data, q)
    foot_in_base = data.oMf[huron.frame_id("l_sole")]
    world_foot = pin.SE3(np.eye(3), np.array([0.0, 0.0775, 0.0]))
    base = world_foot * foot_in_base.inverse()
    q[:7] = pin.SE3ToXYZQUAT(base)
    return q


def test_sagittal_model_matches_3d_sagittal_dynamics(huron, rng):
    """Both feet fixed and both legs together: M and g of the 3D robot reduce to the lumped 3-link model."""
    planar = sagittal_robot(links_from_3d(huron))
    pdata = planar.model.createData()
    for _ in range(5):
        theta = rng.uniform(-0.4, 0.4, 3)
        q = _sagittal_to_3d(huron, theta)
        eps = 1e-6
        G = np.column_stack([
            pin.difference(huron.model, _sagittal_to_3d(huron, theta - eps * e), _sagittal_to_3d(huron, theta + eps * e)) / (2 * eps)
            for e in np.eye(3)
        ])
        data = huron.model.createData()
        M3 = pin.crba(huron.model, data, q)
        M3 = np.triu(M3) + np.triu(M3, 1).T
        g3 = pin.computeGeneralizedGravity(huron.model, data, q)
        Ms = pin.crba(planar.model, pdata, theta)
        Ms = np.triu(Ms) + np.triu(Ms, 1).T
        gs = pin.computeGeneralizedGravity(planar.model, pdata, theta)
        assert np.allclose(G.T @ M3 @ G, Ms, atol=1e-6)
        assert np.allclose(G.T @ g3, gs, atol=1e-5)


def test_thesis_table1_is_one_leg_of_the_3d_model(huron):
    """Table 1's crus and thigh are one leg's shank + ankle link and thigh (huron.md)."""
    crus, thigh, hip = THESIS_LINKS
    assert crus.mass == pytest.approx(3.4875 + 2.4242, abs=1e-4)
    assert thigh.mass == pytest.approx(4.2544, abs=2e-3)
    assert hip.mass == pytest.approx(3.4072 + 3.90089 + 1.6968 + 1.1884, abs=1e-4)
    lumped = links_from_3d(huron)
    assert lumped[1].com_z == pytest.approx(thigh.com_z, abs=5e-4)
    assert lumped[0].length == pytest.approx(0.370, abs=1e-9)
    planar = robots.load("huron_sagittal")
    assert planar.nq == 3 and not planar.floating_base
    assert planar.mass == pytest.approx(crus.mass + thigh.mass + hip.mass)


def test_bad_urdf_raises_urdf_error(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot>")
    desc = RobotDescription("x", str(bad), feet={})
    with pytest.raises(robots.UrdfError, match="not well-formed"):
        load_robot(desc)
    with pytest.raises(robots.UrdfError, match="file not found"):
        load_robot(RobotDescription("x", str(tmp_path / "missing.urdf"), feet={}))
    with pytest.raises(robots.UrdfError, match="no link 'foot'"):
        replace_collision("<robot name='x'><link name='a'/></robot>", "foot", (0.2, 0.1, 0.03), (0.0, 0.0, 0.0))


def test_missing_frame_and_unknown_robot(huron):
    desc = RobotDescription(
        "huron", huron.description.urdf,
        feet={"left": FootDescription("no_such_sole", SoleRectangle(0.1, 0.05, 0.04))},
    )
    with pytest.raises(robots.FrameNotFoundError, match="no_such_sole"):
        load_robot(desc)
    with pytest.raises(robots.RobotDescriptionError, match="known robots"):
        robots.load("atlas")
    with pytest.raises(robots.RobotDescriptionError):
        SoleRectangle(0.0, 0.0, 0.04)


def test_any_urdf_biped_without_editing_the_library(tmp_path):
    """A user describes another biped (here: HURON's URDF under new frame names) with a description only."""
    text = open(robots.huron.URDF_PATH).read().replace('"l_sole"', '"left_foot_sole"').replace('"r_sole"', '"right_foot_sole"')
    text = text.replace('link="l_sole"', 'link="left_foot_sole"').replace('link="r_sole"', 'link="right_foot_sole"')
    path = tmp_path / "biped.urdf"
    path.write_text(text)
    sole = SoleRectangle(front=0.15, back=0.04, half_width=0.035)
    desc = RobotDescription("biped", str(path), feet={
        "left": FootDescription("left_foot_sole", sole), "right": FootDescription("right_foot_sole", sole)},
        nominal_posture={"l_knee": 0.3, "r_knee": 0.3})
    robot = load_robot(desc)
    assert len(robot.corner_frames("left")) == 4
    assert robot.model.existFrame("left_foot_sole_corner_0")
    assert robot.nominal_configuration()[robot.model.joints[robot.model.getJointId("l_knee")].idx_q] == 0.3


def test_standing_configuration_puts_the_soles_on_the_ground(huron_bent):
    q = huron_bent.nominal_configuration()
    assert np.allclose(huron_bent.standing_configuration(q[7:]), q)
    straight = huron_bent.standing_configuration(np.zeros(huron_bent.na))
    assert np.isclose(huron_bent.sole_corners(straight)[:, 2].min(), 0.0, atol=1e-12)
    with pytest.raises(robots.RobotDescriptionError, match="12 actuated joints"):
        huron_bent.standing_configuration(np.zeros(3))


@pytest.mark.parametrize("name", robots.available())
def test_floating_base_names_the_loaded_model_s_base(name):
    assert robots.floating_base(name) == robots.load(name).floating_base
    with pytest.raises(robots.RobotDescriptionError, match="unknown robot"):
        robots.floating_base("nosuch")
