"""Models of Sections 13.1.3 and 13.2 through kp.simulate: closed-form motions, the combinator of
Section 13.2.4 against the book's named models, and errors naming the bad parameter."""

import math

import numpy as np
import pytest

import kinoplan as kp

S = kp.systems
rng = np.random.default_rng(20261213)


def _final(system, x0, controls, integrator="rk45", step=0.05):
    return kp.simulate(system, x0, controls, integrator=integrator, step=step, rtol=1e-11, atol=1e-13)


def test_airplane_helix_closed_form():
    V, uz, w, theta0 = 1.5, 0.3, 0.5, 0.4
    plane = S.Airplane(max_climb_rate=0.8, max_yaw_rate=0.9, speed=V)
    assert plane.state_names == ["x", "y", "z", "theta"]
    assert plane.action_names == ["u_z", "u_omega"]
    traj = _final(plane, [1.0, 2.0, 3.0, theta0], [([uz, w], 6.0)])
    theta = theta0 + w * traj.t
    centre = np.array([1.0 - V / w * math.sin(theta0), 2.0 + V / w * math.cos(theta0)])
    np.testing.assert_allclose(traj.x[:, 0], centre[0] + V / w * np.sin(theta), atol=1e-8)
    np.testing.assert_allclose(traj.x[:, 1], centre[1] - V / w * np.cos(theta), atol=1e-8)
    np.testing.assert_allclose(traj.x[:, 2], 3.0 + uz * traj.t, atol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(traj.x[:, :2] - centre, axis=1), V / w, rtol=1e-9)


def test_circle_trapped_rotates_clockwise_on_its_circle():
    sys = S.CircleTrapped(max_rate=2.0)
    x0, u = np.array([1.2, -0.5]), 0.7
    traj = _final(sys, x0, [([u], 5.0)])
    c, s = np.cos(u * traj.t), np.sin(u * traj.t)
    np.testing.assert_allclose(traj.x[:, 0], x0[0] * c + x0[1] * s, atol=1e-9)
    np.testing.assert_allclose(traj.x[:, 1], -x0[0] * s + x0[1] * c, atol=1e-9)
    np.testing.assert_allclose(np.sum(traj.x**2, axis=1), 1.69, rtol=1e-10)


def test_box_pusher_arcs_and_no_reverse():
    a, b, L = -0.3, 0.6, 1.5
    box = S.BoxPusher(a, b, wheelbase=L)
    assert box.min_left_radius == pytest.approx(L / math.tan(b))
    assert box.min_right_radius == pytest.approx(L / math.tan(-a))
    np.testing.assert_array_equal(box.action_lower, [0.0, a])
    for steer, sign in ((b, 1.0), (a, -1.0)):
        radius = L / math.tan(abs(steer))
        traj = _final(box, [0, 0, 0], [([1.0, steer], 4.0)])
        np.testing.assert_allclose(np.hypot(traj.x[:, 0], traj.x[:, 1] - sign * radius), radius, rtol=1e-9)
    with pytest.raises(ValueError, match=r"controls\[0\].u lies outside the action set"):
        kp.simulate(box, [0, 0, 0], [([-0.5, 0.0], 1.0)])


def test_plate_ball_rolls_along_a_latitude_on_a_circle_of_radius_rho_cot_theta():
    rho, theta0, u1, psi0 = 0.7, 0.5, 0.8, 0.3
    ball = S.PlateBall(radius=rho, max_rate=2.0)
    assert ball.state_names == ["theta", "phi", "x", "y", "psi"]
    assert ball.angle_mask == [False, True, False, False, True]
    traj = _final(ball, [theta0, 0.1, 0.4, 0.2, psi0], [([u1, 0.0], 4.0)])
    radius = rho / math.tan(theta0)
    centre = np.array([0.4 + radius * math.cos(psi0), 0.2 - radius * math.sin(psi0)])
    np.testing.assert_allclose(np.linalg.norm(traj.x[:, 2:4] - centre, axis=1), radius, rtol=1e-9)
    np.testing.assert_allclose(traj.x[:, 0], theta0, atol=1e-12)
    # No slip: the contact point moves at rho |u| in the plane.
    for _ in range(20):
        x = rng.uniform(-1.4, 1.4, 5)
        u = rng.uniform(-2, 2, 2)
        v = ball.f(x, u)
        assert v[2] ** 2 + v[3] ** 2 == pytest.approx(rho**2 * (u @ u), rel=1e-13)


def test_nonholonomic_integrator_bracket_loop_moves_x3_by_two_e_squared():
    sys = S.NonholonomicIntegrator()
    x0, e = [0.3, -0.7, 0.2], 0.4
    loop = [([1, 0], e), ([0, 1], e), ([-1, 0], e), ([0, -1], e)]
    final = kp.simulate(sys, x0, loop, integrator="rk4", step=0.1).final_state
    np.testing.assert_allclose(final, [0.3, -0.7, 0.2 + 2 * e * e], atol=1e-13)


def test_linear_system_exact_matches_rk45_and_the_oscillator():
    A = [[0, math.sqrt(2), 1], [1, -1, 4], [2, 0, 1]]  # Example 13.5 (13.38)
    B = [[1, 0], [0, 1], [1, 1]]
    sys = S.LinearSystem(A, B, u_max=2.0)
    np.testing.assert_array_equal(sys.A, A)
    np.testing.assert_array_equal(sys.B, B)
    assert sys.state_names == ["x1", "x2", "x3"] and sys.action_names == ["u1", "u2"]
    controls = [([0.5, -1.0], 0.6), ([-1.0, 0.3], 0.8)]
    exact = kp.simulate(sys, [0.1, -0.2, 0.3], controls, integrator="exact", step=0.05).final_state
    numeric = _final(sys, [0.1, -0.2, 0.3], controls).final_state
    np.testing.assert_allclose(exact, numeric, rtol=1e-9)
    jx, ju = sys.jacobians([1, 2, 3], [0.1, 0.2])
    np.testing.assert_array_equal(jx, A)
    np.testing.assert_array_equal(ju, B)
    # x'' = -w^2 x + u: x(t) = u/w^2 + (x0 - u/w^2) cos wt + (v0/w) sin wt.
    w, u = 1.7, 0.4
    osc = S.LinearSystem([[0, 1], [-w * w, 0]], [[0], [1]])
    traj = kp.simulate(osc, [0.5, -0.3], [([u], 3.3)], integrator="exact", step=0.1)
    xe = u / w**2
    np.testing.assert_allclose(
        traj.x[:, 0], xe + (0.5 - xe) * np.cos(w * traj.t) - 0.3 / w * np.sin(w * traj.t), atol=1e-12
    )
    # Above the stack bound the same system still works (heap-sized states).
    big = S.LinearSystem(-np.eye(20), np.ones((20, 1)))
    final = kp.simulate(big, np.ones(20), [([1.0], 1.0)], integrator="exact").final_state
    np.testing.assert_allclose(final, 1.0, atol=1e-12)  # x = 1 is the equilibrium of x' = -x + 1


@pytest.mark.parametrize(
    "A, B, match",
    [
        (np.ones((2, 3)), np.ones((2, 1)), "A must be square"),
        (np.eye(3), np.ones((2, 1)), "B must have n = 3 rows"),
        (np.eye(2), np.ones((2, 0)), "at least one column"),
        (np.array([[0.0, math.nan], [0.0, 0.0]]), np.ones((2, 1)), "A must be finite"),
        (np.eye(2), np.array([[math.inf], [0.0]]), "B must be finite"),
    ],
)
def test_linear_system_shape_errors(A, B, match):
    with pytest.raises(ValueError, match=match):
        S.LinearSystem(A, B)


def test_linear_system_bad_bound():
    with pytest.raises(ValueError, match="u_max"):
        S.LinearSystem(np.eye(2), np.ones((2, 1)), u_max=-1.0)


def _same_f(a, b, to_b=lambda u: u, state_range=1.2, points=100):
    for _ in range(points):
        x = rng.uniform(-state_range, state_range, a.state_dim)
        u = rng.uniform(-1, 1, a.action_dim)
        np.testing.assert_allclose(a.f(x, u), b.f(x, to_b(u)), rtol=1e-14, atol=1e-15)


def test_add_integrators_reproduces_the_named_models():
    better = S.add_integrators(S.Unicycle(), ["u_s"])
    assert better.state_names == ["x", "y", "theta", "s"] and better.action_names == ["u_a", "u_omega"]
    _same_f(S.BetterUnicycle(), better)
    second = S.add_integrators(S.Unicycle(), ["u_s", "u_omega"], max_rates=[1.0, 1.0])
    assert second.state_names == S.SecondOrderUnicycle().state_names
    assert second.action_names == ["u_a", "u_alpha"]
    _same_f(S.SecondOrderUnicycle(), second)
    # (13.47), (13.48): s = 1 fixed, so the combinator's u_s is 1.
    steered = S.add_integrators(S.SimpleCar(wheelbase=1.4), "u_phi", max_rates=0.8)
    assert steered.state_names == ["x", "y", "theta", "phi"] and steered.action_names == ["u_s", "u_omega"]
    np.testing.assert_array_equal(steered.action_upper, [1.0, 0.8])
    _same_f(S.ContinuousSteeringCar(wheelbase=1.4), steered, lambda u: [1.0, u[0]], state_range=1.0)
    smooth = S.add_integrators(steered, ["u_omega"])
    assert smooth.state_names == ["x", "y", "theta", "phi", "omega"] and smooth.action_names == ["u_s", "u_alpha"]
    _same_f(S.SmoothSteeringCar(wheelbase=1.4), smooth, lambda u: [1.0, u[0]], state_range=0.8)
    drive = S.add_integrators(S.DifferentialDrive(wheel_radius=0.3, axle_length=0.8), [0, 1])
    assert drive.state_names == ["x", "y", "theta", "omega_l", "omega_r"] and drive.action_names == ["u_l", "u_r"]
    assert drive.integrated_actions == [0, 1]
    _same_f(S.SmoothDifferentialDrive(wheel_radius=0.3, axle_length=0.8), drive)


def test_integrated_system_simulates_the_closed_form_and_keeps_jacobians():
    # Speed integrated: s = s0 + u_a t and the distance s0 t + u_a t^2 / 2 along the heading.
    better = S.add_integrators(S.Unicycle(), "u_s", max_rates=0.5)
    s0, ua, theta = 0.2, 0.5, 0.7
    traj = kp.simulate(better, [1, -1, theta, s0], [([ua, 0.0], 1.5)], integrator="rk4", step=0.01)
    d = s0 * traj.t + ua * traj.t**2 / 2
    np.testing.assert_allclose(traj.x[:, 0], 1 + d * math.cos(theta), atol=1e-12)
    np.testing.assert_allclose(traj.x[:, 3], s0 + ua * traj.t, atol=1e-12)
    with pytest.raises(ValueError, match="needs a linear system"):
        kp.simulate(better, [0, 0, 0, 0], [([0.1, 0.0], 1.0)], integrator="exact")
    # The closed-form Jacobians of SimpleCar carry through, and agree with central differences.
    smooth = S.add_integrators(S.add_integrators(S.SimpleCar(), "u_phi"), "u_omega")
    x, u = np.array([0.1, -0.2, 0.3, 0.2, -0.1]), np.array([0.7, 0.4])
    jx, ju = smooth.jacobians(x, u)
    h = 1e-6
    fd_x = np.column_stack([(smooth.f(x + h * e, u) - smooth.f(x - h * e, u)) / (2 * h) for e in np.eye(5)])
    fd_u = np.column_stack([(smooth.f(x, u + h * e) - smooth.f(x, u - h * e)) / (2 * h) for e in np.eye(2)])
    np.testing.assert_allclose(jx, fd_x, atol=1e-8)
    np.testing.assert_allclose(ju, fd_u, atol=1e-8)


def test_add_integrators_names_and_bounds():
    pend = S.add_integrators(S.Pendulum(), ["u_f"], max_rates=5.0, state_names=["force"])
    assert pend.state_names == ["theta", "theta_dot", "force"]
    assert pend.action_names == ["u_f_dot"]
    np.testing.assert_array_equal(pend.action_upper, [5.0])
    rs = S.add_integrators(S.SimpleCar(speeds="reeds_shepp"), ["u_phi"])
    # The gears stay gears: u_s in {-1, 0, 1}, so 0.5 is not an action.
    with pytest.raises(ValueError, match="outside the action set"):
        kp.simulate(rs, [0, 0, 0, 0], [([0.5, 0.0], 1.0)])
    kp.simulate(rs, [0, 0, 0, 0], [([1.0, 0.0], 1.0)])
    lin = S.add_integrators(S.LinearSystem(np.eye(2), np.eye(2)), [1])
    assert lin.state_names == ["x1", "x2", "u2"]
    assert lin.action_names == ["u1", "u2_dot"]


@pytest.mark.parametrize(
    "call, error, match",
    [
        (lambda: S.add_integrators(S.Unicycle(), ["u_x"]), ValueError, "'u_x' is not an action"),
        (lambda: S.add_integrators(S.Unicycle(), [2]), ValueError, r"integrators\[0\].action must lie in \[0, 2\)"),
        (lambda: S.add_integrators(S.Unicycle(), ["u_s", 0]), ValueError, "integrated twice"),
        (lambda: S.add_integrators(S.Unicycle(), []), ValueError, "at least one"),
        (lambda: S.add_integrators(S.Unicycle(), ["u_s"], max_rates=-1.0), ValueError, "max_rate"),
        (lambda: S.add_integrators(S.Unicycle(), [0, 1], max_rates=[1, 2, 3]), ValueError, "max_rates has 3"),
        (lambda: S.add_integrators(S.Unicycle(), [1.5]), TypeError, "name or index"),
        (lambda: S.add_integrators(object(), [0]), TypeError, "system must be one of"),
    ],
)
def test_add_integrators_errors(call, error, match):
    with pytest.raises(error, match=match):
        call()


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: S.BoxPusher(0.1, 0.5), "a must lie"),
        (lambda: S.BoxPusher(-0.5, 1.6), "b must lie"),
        (lambda: S.BoxPusher(-0.5, 0.5, wheelbase=0.0), "wheelbase"),
        (lambda: S.Airplane(max_climb_rate=0.0), "max_climb_rate"),
        (lambda: S.Airplane(max_yaw_rate=-1.0), "max_yaw_rate"),
        (lambda: S.Airplane(speed=math.nan), "speed"),
        (lambda: S.PlateBall(radius=0.0), "radius"),
        (lambda: S.CircleTrapped(max_rate=0.0), "max_rate"),
        (lambda: S.NonholonomicIntegrator(max_rate=-2.0), "max_rate"),
        (lambda: S.BetterUnicycle(max_acceleration=0.0), "max_acceleration"),
        (lambda: S.SecondOrderUnicycle(max_angular_acceleration=0.0), "max_angular_acceleration"),
        (lambda: S.ContinuousSteeringCar(wheelbase=-1.0), "wheelbase"),
        (lambda: S.ContinuousSteeringCar(max_steer=2.0), "max_steer"),
        (lambda: S.SmoothSteeringCar(wheelbase=0.0), "wheelbase"),
        (lambda: S.SmoothDifferentialDrive(wheel_radius=0.0, axle_length=1.0), "wheel_radius"),
        (lambda: S.SmoothDifferentialDrive(wheel_radius=1.0, axle_length=0.0), "axle_length"),
    ],
)
def test_bad_parameters_raise_value_error_naming_them(make, name):
    with pytest.raises(ValueError, match=name):
        make()


def test_every_model_simulates_from_rest():
    models = [
        (S.BoxPusher(-0.5, 0.5), [0.5, 0.1]),
        (S.Airplane(), [0.1, 0.2]),
        (S.PlateBall(), [0.1, 0.2]),
        (S.CircleTrapped(), [0.3]),
        (S.LinearSystem(np.eye(2), np.eye(2), u_max=1.0), [0.1, 0.2]),
        (S.NonholonomicIntegrator(), [0.1, 0.2]),
        (S.BetterUnicycle(), [0.1, 0.2]),
        (S.SecondOrderUnicycle(), [0.1, 0.2]),
        (S.ContinuousSteeringCar(), [0.1]),
        (S.SmoothSteeringCar(), [0.1]),
        (S.SmoothDifferentialDrive(), [0.1, 0.2]),
        (S.add_integrators(S.Airplane(), ["u_z"]), [0.1, 0.2]),
    ]
    for system, u in models:
        x0 = np.zeros(system.state_dim)
        # Compare RK4 with RK45 on a short horizon: both integrate the same f through the binding.
        a = kp.simulate(system, x0, [(u, 1.0)], integrator="rk4", step=0.01).final_state
        b = _final(system, x0, [(u, 1.0)]).final_state
        np.testing.assert_allclose(a, b, atol=1e-9, err_msg=repr(system))
