"""The wheeled systems of Section 13.1.2 from Python, against closed forms and geometry."""

import math

import numpy as np
import pytest

import kinoplan as kp


def _car_arc(x0, s, phi, wheelbase, t):
    """(13.15) under constant (s, phi): a circle of radius L / tan(phi) (Figure 13.1)."""
    omega = s * math.tan(phi) / wheelbase
    radius = s / omega
    theta = x0[2] + omega * t
    return np.array(
        [
            x0[0] + radius * (math.sin(theta) - math.sin(x0[2])),
            x0[1] - radius * (math.cos(theta) - math.cos(x0[2])),
            math.remainder(theta, 2 * math.pi),
        ]
    )


@pytest.mark.parametrize("speeds", ["continuous", "reeds_shepp", "dubins"])
def test_car_arc_of_radius_wheelbase_over_tan_phi(speeds):
    car = kp.systems.SimpleCar(wheelbase=2.0, max_steer=0.5, speeds=speeds)
    assert car.state_names == ["x", "y", "theta"] and car.action_names == ["u_s", "u_phi"]
    assert car.minimum_turning_radius == pytest.approx(2.0 / math.tan(0.5))
    x0 = [0.5, -1.0, 0.2]
    traj = kp.simulate(car, x0, [([1.0, 0.5], 2.5)], integrator="rk45", rtol=1e-11, atol=1e-12)
    np.testing.assert_allclose(traj.final_state, _car_arc(x0, 1.0, 0.5, 2.0, 2.5), atol=1e-8)


def test_car_speed_sets_are_enforced():
    dubins = kp.systems.SimpleCar(speeds="dubins")
    with pytest.raises(ValueError, match="outside the action set"):
        kp.simulate(dubins, [0, 0, 0], [([-1.0, 0.0], 1.0)])
    rs = kp.systems.SimpleCar(speeds="reeds_shepp")
    kp.simulate(rs, [0, 0, 0], [([-1.0, 0.3], 1.0)])
    with pytest.raises(ValueError, match="outside the action set"):
        kp.simulate(rs, [0, 0, 0], [([0.5, 0.3], 1.0)])


def test_differential_drive_forms_agree():
    wheels = kp.systems.DifferentialDrive(wheel_radius=0.1, axle_length=0.4, max_wheel_speed=5)
    tr = kp.systems.DifferentialDrive(wheel_radius=0.1, axle_length=0.4, form="translate_rotate", max_wheel_speed=5)
    assert wheels.action_names == ["u_l", "u_r"] and tr.action_names == ["u_omega", "u_psi"]
    x = [0.3, 0.1, 1.1]
    u_l, u_r = 2.0, 4.5
    np.testing.assert_allclose(wheels.f(x, [u_l, u_r]), tr.f(x, [(u_l + u_r) / 2, u_r - u_l]), atol=1e-15)
    # Opposite wheel speeds: rotation in place (Figure 13.3b).
    traj = kp.simulate(wheels, x, [([-3.0, 3.0], 1.0)], integrator="rk4", step=0.01)
    np.testing.assert_allclose(traj.x[:, :2], np.tile(x[:2], (len(traj.t), 1)), atol=1e-14)


def test_trailer_hitch_points_roll_without_side_slip():
    hitches = [0.7, 1.2, 0.9]
    car = kp.systems.TrailerCar(wheelbase=1.0, max_steer=0.6, hitch_lengths=hitches)
    assert car.state_names == ["x", "y", "theta_0", "theta_1", "theta_2", "theta_3"]
    assert car.angle_mask == [False, False, True, True, True, True]
    traj = kp.simulate(car, [0, 0, 0, 0.3, -0.2, 0.4], [([1.0, 0.4], 3.0), ([-0.8, -0.2], 2.0)], step=0.001)
    # Axle centres p_i = p_{i-1} - d_i (cos theta_i, sin theta_i); their finite-difference
    # velocities must be along the trailer's heading (away from the ends and from the switch of
    # actions at t = 3, where the velocity jumps and a central difference straddles the jump).
    p = traj.x[:, :2]
    smooth = (np.abs(traj.t - 3.0) > 0.005) & (traj.t > 0.005) & (traj.t < 4.995)
    for i, d in enumerate(hitches, start=1):
        theta = traj.x[:, 2 + i]
        p = p - d * np.column_stack([np.cos(theta), np.sin(theta)])
        v = np.gradient(p, traj.t, axis=0)
        side = -v[:, 0] * np.sin(theta) + v[:, 1] * np.cos(theta)
        assert np.max(np.abs(side[smooth])) < 1e-5


def test_jacobians_match_finite_differences():
    car = kp.systems.SimpleCar(wheelbase=1.3)
    x, u = [0.1, 0.2, 0.9], [0.7, -0.3]
    a, b = car.jacobians(x, u)
    eps = 1e-6
    for j in range(3):
        dx = np.zeros(3)
        dx[j] = eps
        np.testing.assert_allclose(a[:, j], (car.f(x + dx, u) - car.f(x - dx, u)) / (2 * eps), atol=1e-8)
    for j in range(2):
        du = np.zeros(2)
        du[j] = eps
        np.testing.assert_allclose(b[:, j], (car.f(x, u + du) - car.f(x, u - du)) / (2 * eps), atol=1e-8)
    trailer = kp.systems.TrailerCar(hitch_lengths=[1.0, 1.0])
    a, b = trailer.jacobians([0, 0, 0.1, 0.2, 0.3], [1.0, 0.1])
    assert a.shape == (5, 5) and b.shape == (5, 2)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: kp.systems.SimpleCar(wheelbase=-1.0), "wheelbase"),
        (lambda: kp.systems.SimpleCar(max_steer=1.6), "max_steer"),
        (lambda: kp.systems.SimpleCar(max_steer=math.pi / 2), "max_steer"),
        (lambda: kp.systems.SimpleCar(speeds="warp"), "speeds"),
        (lambda: kp.systems.DifferentialDrive(wheel_radius=0.0), "wheel_radius"),
        (lambda: kp.systems.DifferentialDrive(form="tank"), "form"),
        (lambda: kp.systems.TrailerCar(hitch_lengths=[1.0, -1.0]), r"hitch_lengths\[1\]"),
        (lambda: kp.systems.TrailerCar(hitch_lengths=[1.0] * 40), "trailers"),
    ],
)
def test_bad_parameters_name_the_parameter(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_tricycle_allows_full_lock():
    tricycle = kp.systems.SimpleCar(wheelbase=1.0, max_steer=math.pi / 2, speeds="tricycle")
    assert tricycle.minimum_turning_radius == 0.0
    np.testing.assert_allclose(tricycle.f([0, 0, 0.4], [1.0, math.pi / 2]), [0, 0, 1.0], atol=1e-15)
