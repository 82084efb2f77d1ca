"""The recovery step's pure parts: the Bezier CoM and Gaussian swing generators (endpoints exact,
continuity, velocities and accelerations against finite differences), and Eq. 61-64."""

import numpy as np
import pytest

from wbc.balance import (applied_push_factor, capturable_impulse, capture_point, damped_momentum_cop, nearest_in_polygon, polygon_centroid,
                         polygon_margin, support_polygon)
from wbc.errors import ParameterError, StateError
from wbc.trajectories import BezierCom, GaussianSwing, quintic


def _check_derivatives(sample, t0, T, h=1e-5):
    for t in np.linspace(t0 + 1e-3, t0 + T - 1e-3, 23):
        p, v, a = sample(t)
        p1, v1, _ = sample(t + h)
        p0, v0, _ = sample(t - h)
        assert np.allclose((p1 - p0) / (2 * h), v, atol=1e-6 * (1 + np.abs(v).max()))
        assert np.allclose((v1 - v0) / (2 * h), a, atol=1e-4 * (1 + np.abs(a).max()))


def test_quintic_profile():
    assert quintic(0.0) == (0.0, 0.0, 0.0) and quintic(1.0) == (1.0, 0.0, 0.0)
    s, ds, dds = quintic(0.5)
    assert s == pytest.approx(0.5) and ds == pytest.approx(1.875) and dds == pytest.approx(0.0)


def test_bezier_com_endpoints_path_and_derivatives():
    path = BezierCom(start=[0.01, 0.0], pivot=[0.0, -0.09], end=[0.15, -0.05], height=0.82, duration=0.4, t0=1.0)
    p, v, a = path.sample(1.0)
    assert np.allclose(p, [0.01, 0.0, 0.82]) and np.allclose(v, 0) and np.allclose(a, 0)
    p, v, a = path.sample(1.4)
    assert np.allclose(p, [0.15, -0.05, 0.82]) and np.allclose(v, 0) and np.allclose(a, 0)
    assert np.allclose(path.sample(0.5)[0], [0.01, 0.0, 0.82]) and np.allclose(path.sample(2.0)[0], [0.15, -0.05, 0.82])
    mid = path.sample(1.2)[0][:2]  # s(1/2) = 1/2: B = (P0 + 2 P1 + P2) / 4, bent towards but not through the pivot
    assert np.allclose(mid, (path.start + 2 * path.pivot + path.end) / 4)
    assert np.linalg.norm(mid - path.pivot) > 0.03
    _check_derivatives(path.sample, 1.0, 0.4)
    with pytest.raises(ParameterError, match="duration"):
        BezierCom([0, 0], [0, 0], [0, 0], 0.8, 0.0)
    with pytest.raises(ParameterError, match="coordinates"):
        BezierCom([0, 0, 0], [0, 0], [0, 0], 0.8, 0.4)


def test_bezier_positions_are_the_sampled_ones():
    path = BezierCom([0.0, 0.0], [0.1, -0.08], [0.3, 0.05], 0.6, duration=0.4, t0=1.0)
    times = np.linspace(0.8, 1.6, 23)
    assert np.allclose(path.positions(times), [path.sample(t)[0] for t in times], atol=1e-12)


def test_gaussian_swing_endpoints_height_and_derivatives():
    start, end = np.array([0.0, 0.09, 0.0]), np.array([0.25, 0.12, 0.0])
    swing = GaussianSwing(start, end, duration=0.4, t0=2.0)
    p, v, _ = swing.sample(2.0)
    assert np.allclose(p, start) and np.allclose(v[:2], 0)
    p, v, _ = swing.sample(2.4)
    assert np.allclose(p, end, atol=1e-12) and np.allclose(v[:2], 0)
    assert swing.sample(2.2)[0][2] == pytest.approx(0.10)  # the bump's peak, exactly
    assert np.allclose(swing.sample(3.0)[0], end) and np.allclose(swing.sample(3.0)[1], 0)
    heights = [swing.sample(t)[0][2] for t in np.linspace(2.0, 2.4, 101)]
    assert min(heights) >= -1e-12 and max(heights) == pytest.approx(0.10, abs=1e-6)
    xs = [swing.sample(t)[0][0] for t in np.linspace(2.0, 2.4, 101)]
    assert np.all(np.diff(xs) >= -1e-12)  # the foot never moves back
    _check_derivatives(swing.sample, 2.0, 0.4)
    with pytest.raises(ParameterError, match="width"):
        GaussianSwing(start, end, 0.4, width=-1.0)


def test_damped_momentum_cop_and_capture_point_on_hand_built_states():
    m, g = 40.0, 9.81
    com = np.array([0.01, 0.0, 0.8])
    # standing still: the CoP under the CoM
    assert np.allclose(damped_momentum_cop(com, np.zeros(6), m, 2.0, 5.0), [0.01, 0.0])
    # pushed forward: L_x = m * 0.5 m/s; only linear damping: p_x = c_x + c_z d_l L_x / (m g)
    p = damped_momentum_cop(com, np.array([20.0, 0, 0, 0, 0, 0]), m, 2.0, 0.0)
    assert p[0] == pytest.approx(0.01 + 0.8 * 2.0 * 20.0 / (m * g)) and p[1] == pytest.approx(0.0)
    # pushed to the left (L_y > 0) moves p_y left; H_y > 0 (pitching forward) moves p_x forward
    p = damped_momentum_cop(com, np.array([0.0, 10.0, 0.0, 0.0, 3.0, 0.0]), m, 2.0, 4.0)
    assert p[0] == pytest.approx(0.01 + 4.0 * 3.0 / (m * g)) and p[1] == pytest.approx(0.8 * 2.0 * 10.0 / (m * g))
    assert damped_momentum_cop(com, np.array([0, 0, 0, 2.0, 0, 0]), m, 0.0, 1.0)[1] == pytest.approx(-2.0 / (m * g))
    xi = capture_point(com, np.array([0.5, -0.2, 0.0]))
    assert np.allclose(xi, [0.01 + 0.5 / np.sqrt(g / 0.8), -0.2 / np.sqrt(g / 0.8)])
    with pytest.raises(StateError, match="normal force"):
        damped_momentum_cop(com, np.zeros(6), m, 1.0, 1.0, vertical_rate=-m * g)
    with pytest.raises(ParameterError, match="damping"):
        damped_momentum_cop(com, np.zeros(6), m, -1.0, 1.0)


def test_the_capture_point_counts_the_angular_momentum_the_ground_must_take_out():
    """H_y = m c_z v about the CoM moves ξ_x as much as a CoM velocity v would (forward pitching
    spent on the ground pushes the CoM forward); H_x > 0 (rolling to the right) moves ξ_y right."""
    m, com, omega = 40.0, np.array([0.01, 0.0, 0.8]), np.sqrt(9.81 / 0.8)
    velocity = np.array([0.3, 0.1, 0.0])
    spun = capture_point(com, velocity, angular_momentum=np.array([0.0, m * 0.8 * 0.2, 0.0]), mass=m)
    assert np.allclose(spun, capture_point(com, velocity + [0.2, 0.0, 0.0]))
    rolled = capture_point(com, velocity, angular_momentum=np.array([m * 0.8 * 0.1, 0.0, 0.0]), mass=m)
    assert rolled[1] == pytest.approx(com[1] + (0.1 - 0.1) / omega) and rolled[0] == pytest.approx(0.01 + 0.3 / omega)
    with pytest.raises(ParameterError, match="positive mass"):
        capture_point(com, velocity, angular_momentum=np.zeros(3))


def test_polygon_margin():
    square = support_polygon(np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0.5, 0.5, 0]]))
    assert len(square) == 4
    assert polygon_margin([0.5, 0.5], square) == pytest.approx(0.5)
    assert polygon_margin([0.9, 0.5], square) == pytest.approx(0.1)
    assert polygon_margin([1.3, 0.5], square) == pytest.approx(-0.3)
    assert polygon_margin([1.3, 1.4], square) == pytest.approx(-0.5)
    with pytest.raises(StateError, match="3 points"):
        support_polygon(np.zeros((2, 3)))


def test_nearest_point_of_a_polygon():
    square = support_polygon(np.array([[0, 0], [1, 0], [1, 1], [0, 1]]))
    assert np.allclose(nearest_in_polygon([0.3, 0.6], square), [0.3, 0.6])  # inside: itself
    assert np.allclose(nearest_in_polygon([1.4, 0.5], square), [1.0, 0.5])  # past an edge: its foot
    assert np.allclose(nearest_in_polygon([1.5, -2.0], square), [1.0, 0.0])  # past a corner: the corner
    diamond = support_polygon(np.array([[1, 0], [0, 1], [-1, 0], [0, -1]]))
    assert np.allclose(nearest_in_polygon([1.0, 1.0], diamond), [0.5, 0.5])


def test_polygon_centroid_is_the_area_centroid():
    square = support_polygon(np.array([[0, 0], [2, 0], [2, 1], [0, 1]]))
    assert np.allclose(polygon_centroid(square), [1.0, 0.5])
    # two soles, the left 0.3 m ahead: the hull's area centroid, not its vertices' mean
    soles = np.array([[0.1, -0.15], [0.1, -0.05], [-0.1, -0.05], [-0.1, -0.15],
                      [0.4, 0.15], [0.4, 0.05], [0.2, 0.05], [0.2, 0.15]])
    hull = support_polygon(soles)
    centroid = polygon_centroid(hull)
    assert polygon_margin(centroid, hull) > 0 and centroid[1] == pytest.approx(0.0, abs=1e-12)
    assert centroid[0] == pytest.approx(0.15)  # by symmetry about the middle of the two soles
    with pytest.raises(StateError, match="centroid"):
        polygon_centroid(hull[::-1])  # clockwise


def test_a_retargeted_swing_bends_without_a_jump():
    swing = GaussianSwing([0.0, 0.09, 0.0], [0.10, 0.12, -0.02], duration=0.3, height=0.05, t0=1.0)
    t = 1.1
    bent = swing.retarget(np.array([0.30, 0.20, -0.02]), t)
    assert np.allclose(bent.sample(t)[0], swing.sample(t)[0], atol=1e-12)  # no position jump now
    assert np.allclose(bent.sample(1.3)[0], [0.30, 0.20, -0.02], atol=1e-12)  # the new end, exactly
    assert bent.sample(1.2)[0][0] > swing.sample(1.2)[0][0] + 0.05  # and on the way there
    assert np.allclose(swing.retarget(np.array([0.2, 0.1, 0.0]), 0.5).start, swing.start)  # before lift-off
    assert np.allclose(swing.retarget(np.array([0.2, 0.1, 0.0]), 2.0).sample(2.0)[0], [0.2, 0.1, 0.0])
    _check_derivatives(bent.sample, 1.0, 0.3)
    times = np.linspace(0.9, 1.4, 17)  # the vectorised curve is sample()'s positions, clamped outside
    assert np.allclose(bent.positions(times), [bent.sample(t)[0] for t in times], atol=1e-12)


def test_capturable_impulse_lands_the_capture_point_on_the_new_edge():
    m, z, c0, p, edge, T = 37.0, 0.6, 0.04, 0.157, 0.507, 0.33
    impulse = capturable_impulse(m, z, c0, p, edge, T)
    omega = np.sqrt(9.81 / z)
    c, v, dt = c0, impulse / m, 1e-5  # integrate the pendulum with the CoP held on the stance edge
    for _ in range(int(round(T / dt))):
        v += omega**2 * (c - p) * dt
        c += v * dt
    assert c + v / omega == pytest.approx(edge, abs=1e-3)
    assert capturable_impulse(m, z, c0, p, edge, 0.0) == pytest.approx(m * omega * (edge - c0))  # step at once
    assert capturable_impulse(m, z, c0, p, edge, 0.5) < impulse  # later is less
    with pytest.raises(ParameterError):
        capturable_impulse(m, -1.0, c0, p, edge, T)


def test_the_push_as_applied_lands_the_capture_point_on_the_new_edge_at_the_bound():
    """capturable_impulse times applied_push_factor against the moment balance about the CoP,
    integrated: a point mass at constant height z_c from rest, its CoP on the stance edge, a constant
    push F at z_p for T_p, d/dt (m z_c ċ) = F z_p + m g (c − p). At touchdown the capture point is on
    the new edge at the bound: behind it by 1 % under, past it by 1 % over."""
    m, zc, zp, c0, p, edge, T, Tp = 37.0, 0.6, 1.0, 0.04, 0.157, 0.507, 0.33, 0.1
    omega = np.sqrt(9.81 / zc)
    bound = capturable_impulse(m, zc, c0, p, edge, T) * applied_push_factor(zc, zp, Tp)

    def capture_at_touchdown(impulse: float) -> float:
        c, v, dt = c0, 0.0, 1e-5
        for k in range(int(round(T / dt))):
            push = impulse / Tp * zp if k * dt < Tp else 0.0
            v += (push + m * 9.81 * (c - p)) / (m * zc) * dt
            c += v * dt
        return c + v / omega

    assert capture_at_touchdown(bound) == pytest.approx(edge, abs=1e-3)
    assert capture_at_touchdown(0.99 * bound) < edge < capture_at_touchdown(1.01 * bound)
    assert applied_push_factor(zc, zc, 1e-6) == pytest.approx(1.0, abs=1e-5)  # an impulse on the CoM
    with pytest.raises(ParameterError):
        applied_push_factor(zc, zp, 0.0)


@pytest.mark.parametrize("direction", [5.0, 22.5, 45.0, 157.5])
def test_the_one_step_bound_off_the_axes_against_the_pendulum_integrated(direction):
    """Off the axes the bound is where no foothold in reach captures the pendulum any more: the
    linear inverted pendulum integrated (steps of 0.1 ms) with its CoP at the stance sole's point
    nearest the capture point, the soles built here from the robot's sole rectangles, ends the step
    inside the support of both soles for some foothold on a 5 mm grid of the reach 3 % under the
    bound (its capture point then some 1.2 cm nearer), and for none 3 % over it. The foot on the
    push's side steps, or either for a push within 5.7° of x. Mirrored, the same bound."""
    import math

    import robots
    from robots.description import SoleRectangle
    from scenarios.bounds import _stance, step_bound_ns
    from scenarios.controllers.stepping import SteppingGains
    from wbc import ModelState
    from wbc.balance import GRAVITY, polygon_margin, support_polygon

    g, reach = SteppingGains(), SteppingGains().planner
    mass, com, _, _ = _stance("huron_bent")
    robot = robots.load("huron_bent")
    state = ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))
    soles = {}
    for side in ("left", "right"):
        sole, frame = robot.foot(side).sole, robot.foot(side).sole_frame
        shrunk = SoleRectangle(sole.front - g.sole_margin, sole.back - g.sole_margin, sole.half_width - g.sole_margin)
        origin = state.frame_placement(robot.frame_id(frame)).translation[:2]  # the nominal soles face x, flat
        soles[side] = (origin + [(sole.front - sole.back) / 2, 0.0], support_polygon(shrunk.corners()[:, :2] + origin))
    width = max(reach.min_width, soles["left"][0][1] - soles["right"][0][1])
    omega, angle = math.sqrt(GRAVITY / com[2]), math.radians(direction)
    push = np.array([math.cos(angle), math.sin(angle)])
    feet = ["left", "right"] if abs(push[1]) <= reach.lateral_threshold * abs(push[0]) else ["left" if push[1] > 0 else "right"]
    bound = step_bound_ns("huron_bent", direction)
    assert bound == pytest.approx(step_bound_ns("huron_bent", -direction))

    def best_margin(impulse):
        margins = []
        for swing in feet:
            stance = "right" if swing == "left" else "left"
            (centre, stance_polygon), (swing_centre, swing_polygon) = soles[stance], soles[swing]
            c, v = com[:2].copy(), impulse / mass * push
            for _ in range(round((g.lift_ramp + g.step_duration) / 1e-4)):
                p = nearest_in_polygon(c + v / omega, stance_polygon)
                v = v + omega**2 * (c - p) * 1e-4
                c = c + v * 1e-4
            xi, sign = c + v / omega, 1.0 if swing == "left" else -1.0
            margins += [polygon_margin(xi, support_polygon(np.vstack([stance_polygon, swing_polygon - swing_centre
                                                                      + centre + [dx, sign * dy]])))
                        for dx in np.arange(-reach.max_step, reach.max_step + 1e-9, 0.005)
                        for dy in np.arange(width, reach.max_width + 1e-9, 0.005)]
        return max(margins)

    assert best_margin(0.97 * bound) > 0 > best_margin(1.03 * bound)


def test_the_one_step_bounds_of_the_stepping_controller():
    """step_bound_ns along the robot's axes is capturable_impulse at the planner's reach and timing
    from the nominal stance: forward from the stance toe to the new sole's toe max_step ahead,
    backward heel to heel, to the left from the right sole's inner edge to the left sole's outer
    edge max_width from it."""
    from dataclasses import replace

    import robots
    from scenarios.bounds import _stance, scenario_bounds, step_bound_ns, step_push_bound_ns
    from scenarios.controllers.step_planner import PlannerGains
    from scenarios.controllers.stepping import SteppingGains
    from scenarios.thesis import get
    from wbc import ModelState

    mass, com, _, hip = _stance("huron_bent")
    robot = robots.load("huron_bent")
    sole = robot.foot("left").sole
    state = ModelState(robot).update(robot.nominal_configuration(), np.zeros(robot.nv))
    left, right = (state.frame_placement(robot.frame_id(robot.foot(side).sole_frame)).translation for side in ("left", "right"))
    g = SteppingGains()
    T, margin, reach, width = g.lift_ramp + g.step_duration, g.sole_margin, g.planner.max_step, g.planner.max_width
    x = left[0]
    forward = capturable_impulse(mass, com[2], com[0], x + sole.front - margin, x + sole.front + reach - margin, T)
    assert step_bound_ns("huron_bent", 0.0) == pytest.approx(forward)
    backward = capturable_impulse(mass, com[2], -com[0], sole.back - x - margin, sole.back - x + reach - margin, T)
    assert step_bound_ns("huron_bent", 180.0) == pytest.approx(backward)
    inner = right[1] + sole.half_width - margin
    sideways = capturable_impulse(mass, com[2], com[1], inner, right[1] + width + sole.half_width - margin, T)
    assert step_bound_ns("huron_bent", 90.0) == pytest.approx(sideways) and com[1] > inner  # the CoM starts past it
    assert step_bound_ns("huron_bent", -90.0) == pytest.approx(sideways)  # a symmetric robot
    longer = SteppingGains(planner=PlannerGains(max_step=0.5))
    assert step_bound_ns("huron_bent", 0.0, longer) > forward
    factor = step_push_bound_ns("huron_bent", 0.0, 0.1, 0.1) / forward
    assert factor == pytest.approx(applied_push_factor(com[2], hip + 0.1, 0.1)) and 0.6 < factor < 0.8
    bounds, missing = scenario_bounds(get("step-backward-100N"))
    assert bounds["step_bound_ns"] == pytest.approx(backward) and bounds["step_push_bound_ns"] < backward and missing is None
    standing, missing = scenario_bounds(replace(get("step-backward-100N"), controller="momentum"))
    assert "step_bound_ns" not in standing and standing["ankle_bound_ns"] > 0 and missing is None
    _, missing = scenario_bounds(get("step-left-125N"))
    assert "it would stand" in missing  # sideways the step captures less than the feet
    diagonal = get("step-forward-150N")
    diagonal = replace(diagonal, pushes=(replace(diagonal.pushes[0], force=(100.0, 100.0, 0.0)),))
    bounds, _ = scenario_bounds(diagonal)
    assert bounds["step_bound_ns"] == pytest.approx(step_bound_ns("huron_bent", 45.0))
    lifting = replace(diagonal, pushes=(replace(diagonal.pushes[0], force=(100.0, 0.0, 50.0)),))
    assert scenario_bounds(lifting) == ({}, "no bounds for a push that is not horizontal")
    with pytest.raises(ParameterError, match="outlasts"):
        step_push_bound_ns("huron_bent", 0.0, 0.1, 0.5)
