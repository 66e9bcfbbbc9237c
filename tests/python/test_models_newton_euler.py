"""The Newton-Euler models of Section 13.3 through kp.simulate: closed forms, conservation, errors."""

import math

import numpy as np
import pytest

import kinoplan as kp

S = kp.systems


def _quaternion(angle, axis):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis])


def test_lunar_lander_parabola_and_finite_action_set():
    m, fl, fr, fu, g = 2.0, 1.5, 0.7, 5.0, 1.622
    lander = S.LunarLander(m, fl, fr, fu)
    assert lander.gravity == g
    assert lander.state_names == ["q1", "q2", "q1_dot", "q2_dot"]
    assert lander.action_names == ["u_l", "u_r", "u_u"]
    actions = {tuple(u) for u in lander.discrete_actions}
    assert actions == {(a, b, c) for a in (0, 1) for b in (0, 1) for c in (0, 1)}
    x0 = np.array([1.0, 10.0, 0.3, -0.5])
    u = [1.0, 0.0, 1.0]
    traj = kp.simulate(lander, x0, [(u, 3.0)], integrator="rk4", step=0.05)
    # (13.58)-(13.59): constant acceleration, so q(t) = q0 + v0 t + acc t^2 / 2.
    acc = np.array([fl / m, fu / m - g])
    t = traj.t[:, None]
    np.testing.assert_allclose(traj.x[:, :2], x0[:2] + x0[2:] * t + 0.5 * acc * t**2, atol=1e-12)
    np.testing.assert_allclose(traj.x[:, 2:], x0[2:] + acc * t, atol=1e-12)
    # Work-energy: dE = F_thrust . dq.
    dq = traj.final_state[:2] - x0[:2]
    assert lander.energy(traj.final_state) - lander.energy(x0) == pytest.approx(np.dot([fl, fu], dq), rel=1e-12)
    with pytest.raises(ValueError, match="outside the action set"):
        kp.simulate(lander, x0, [([0.5, 0.0, 1.0], 1.0)])


def test_planar_rigid_body_pure_torque_and_world_force():
    m, inertia = 2.0, 0.5
    body = S.PlanarRigidBody(m, inertia, max_force=10.0, max_torque=10.0)
    x0 = np.array([1.0, -2.0, 0.2, 0.4, -0.1, 0.3])
    u = np.array([1.2, -0.6, 0.9])
    traj = kp.simulate(body, x0, [(u, 2.0)], integrator="rk4", step=0.05)
    t = traj.final_state
    T = 2.0
    np.testing.assert_allclose(t[:2], x0[:2] + x0[3:5] * T + 0.5 * u[:2] / m * T**2, atol=1e-12)
    theta = x0[2] + x0[5] * T + 0.5 * u[2] / inertia * T**2
    assert math.remainder(t[2] - theta, 2 * math.pi) == pytest.approx(0.0, abs=1e-11)
    assert body.angle_mask == [False, False, True, False, False, False]


def test_torque_free_rigid_body_conserves_energy_and_angular_momentum():
    q = _quaternion(0.8, [1.0, -2.0, 0.5])
    body = S.RigidBody3D(3.0, [1.0, 2.5, 4.0], [{"position": [0.5, 0, 0], "direction": [0, 1, 0], "max_force": 1.0}])
    x0 = np.concatenate([[0, 1, 2], [0.2, -0.1, 0.3], q, [1.0, -0.7, 2.0]])
    traj = kp.simulate(body, x0, [([0.0], 10.0)], integrator="rk45", step=0.1, rtol=1e-12, atol=1e-13)
    energy = np.array([body.energy(x) for x in traj.x])
    momentum = np.array([body.angular_momentum_world(x) for x in traj.x])
    np.testing.assert_allclose(energy, energy[0], rtol=1e-9)
    np.testing.assert_allclose(momentum, np.broadcast_to(momentum[0], momentum.shape), atol=1e-9 * np.linalg.norm(momentum[0]))
    np.testing.assert_allclose(np.linalg.norm(traj.x[:, 6:10], axis=1), 1.0, atol=1e-14)
    # The body tumbles: omega in the body frame is far from constant.
    assert np.max(np.linalg.norm(traj.x[:, 10:] - x0[10:], axis=1)) > 0.3


def test_rigid_body_centred_thruster_gives_constant_world_acceleration():
    d = np.array([1.0, 2.0, 2.0]) / 3.0
    body = S.RigidBody3D(2.0, np.diag([1.0, 2.0, 3.0]), [([0.0, 0.0, 0.0], 3 * d, 2.0)])
    force, torque = body.body_wrench([1.5])
    np.testing.assert_allclose(force, 1.5 * d, atol=1e-15)
    np.testing.assert_allclose(torque, 0.0, atol=1e-15)
    q = _quaternion(1.1, [0.3, 1.0, -0.2])
    x0 = np.concatenate([[1, -1, 0.5], [0.1, 0.2, -0.3], q, [0, 0, 0]])
    traj = kp.simulate(body, x0, [([1.5], 3.0)], integrator="rk4", step=0.05)
    acc = body.rotation(x0) @ (1.5 * d) / 2.0
    T = 3.0
    np.testing.assert_allclose(traj.final_state[:3], x0[:3] + x0[3:6] * T + 0.5 * acc * T**2, atol=1e-12)
    np.testing.assert_allclose(traj.final_state[6:10], q, atol=1e-14)


def test_skidding_car_straight_and_steady_turn():
    car = S.SkiddingCar()
    assert car.state_names == ["x", "y", "theta", "omega", "v"]
    straight = kp.simulate(car, [0, 0, 0.6, 0, 0], [([0.0], 2.0)], integrator="rk4", step=0.01)
    np.testing.assert_allclose(straight.final_state[:2], 27.0 * 2.0 * np.array([math.cos(0.6), math.sin(0.6)]), rtol=1e-12)
    # Steady state under constant steering: omega = s phi / (L + K s^2), K the understeer gradient.
    m, c_f, c_r, a, b, s, phi = 1460.0, 17000.0, 20000.0, 1.2, 1.5, 27.0, 0.01
    L = a + b
    K = m * (b * c_r - a * c_f) / (L * c_f * c_r)
    turn = kp.simulate(car, [0, 0, 0, 0, 0], [([phi], 25.0)], integrator="rk45", step=0.5, rtol=1e-11, atol=1e-12)
    assert turn.final_state[3] == pytest.approx(s * phi / (L + K * s * s), rel=1e-8)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: S.LunarLander(0.0, 1, 1, 1), "mass"),
        (lambda: S.LunarLander(1.0, -1, 1, 1), "f_left"),
        (lambda: S.LunarLander(1.0, 1, 1, 1, gravity=-1.0), "gravity"),
        (lambda: S.PlanarRigidBody(1.0, 0.0), "inertia"),
        (lambda: S.PlanarRigidBody(1.0, 1.0, force_frame="sideways"), "force_frame"),
        (lambda: S.RigidBody3D(-1.0, [1, 1, 1]), "mass"),
        (lambda: S.RigidBody3D(1.0, [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]), "inertia must be symmetric"),
        (lambda: S.RigidBody3D(1.0, [[1, 2, 0], [2, 1, 0], [0, 0, 1]]), "inertia must be positive definite"),
        (lambda: S.RigidBody3D(1.0, [[1, 0], [0, 1]]), "inertia must be a 3x3 matrix"),
        (
            lambda: S.RigidBody3D(
                1.0,
                [1, 1, 1],
                [
                    {"position": [0, 0, 0], "direction": [1, 0, 0], "max_force": 1.0},
                    ([0, 0, 0], [0, 1, 0], 1.0),
                    {"position": [0, 0, 1], "direction": [0, 0, 0], "max_force": 1.0},
                ],
            ),
            r"thrusters\[2\]\.direction",
        ),
        (lambda: S.RigidBody3D(1.0, [1, 1, 1], [([0, 0], [1, 0, 0], 1.0)]), r"thrusters\[0\]\.position"),
        (lambda: S.RigidBody3D(1.0, [1, 1, 1], [([0, 0, 0], [1, 0, 0], 0.0)]), r"thrusters\[0\]\.max_force"),
        (lambda: S.RigidBody3D(1.0, [1, 1, 1], [{"position": [0, 0, 0], "direction": [1, 0, 0]}]), "missing 'max_force'"),
        (lambda: S.RigidBody3D(1.0, [1, 1, 1], [([0, 0, 0], [1, 0, 0], 1.0)] * 17), "at most 16"),
        (lambda: S.SkiddingCar(speed=0.0), "speed"),
        (lambda: S.SkiddingCar(c_f=-1.0), "c_f"),
        (lambda: S.SkiddingCar(max_steering=2.0), "max_steering"),
    ],
)
def test_bad_parameters_raise_value_error(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_thruster_of_the_wrong_type_is_a_type_error():
    with pytest.raises(TypeError, match=r"thrusters\[0\]"):
        S.RigidBody3D(1.0, [1, 1, 1], [5])


def _models():
    q = _quaternion(0.5, [1.0, 1.0, 0.0])
    body = S.RigidBody3D(
        2.0,
        [[1.0, 0.1, 0.0], [0.1, 2.0, 0.0], [0.0, 0.0, 3.0]],
        [([1, 0, 0], [0, 1, 0], 1.0), ([-1, 0, 0], [0, -1, 0], 1.0), ([0, 0, 1], [1, 0, 0], 2.0), ([0, 0, -1], [-1, 0, 0], 2.0)],
    )
    return [
        (S.LunarLander(1.0, 1.0, 1.0, 3.0), [0.0, 5.0, 0.2, -0.1], [1.0, 0.0, 1.0]),
        (S.PlanarRigidBody(1.0, 0.5, force_frame="body"), [0.0, 0.0, 0.3, 0.1, 0.0, 0.5], [0.5, -0.2, 0.3]),
        (body, np.concatenate([[0, 0, 0], [0.1, 0, 0], q, [0.2, -0.1, 0.3]]), [0.5, 0.2, 1.0, 0.0]),
        (S.SkiddingCar(), [0.0, 0.0, 0.1, 0.05, -0.2], [0.02]),
    ]


@pytest.mark.parametrize("integrator", ["euler", "rk4", "rk45", "cvode"])
def test_every_model_simulates_with_every_integrator(integrator):
    for system, x0, u in _models():
        traj = kp.simulate(system, x0, [(u, 0.5)], integrator=integrator, step=0.05)
        assert traj.x.shape == (11, system.state_dim) and traj.u.shape == (11, system.action_dim)
        assert np.all(np.isfinite(traj.x))
        with pytest.raises(ValueError, match="needs a linear system"):
            kp.simulate(system, x0, [(u, 0.5)], integrator="exact")


def test_reverse_time_simulation_retraces_every_model():
    # (14.20): integrating x' = -f backward from the final state returns to x0.
    for system, x0, u in _models():
        forward = kp.simulate(system, x0, [(u, 1.0)], integrator="rk45", step=0.1, rtol=1e-12, atol=1e-13)
        back = kp.simulate(system, forward.final_state, [(u, 1.0)], integrator="rk45", step=0.1, reverse=True,
                           rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(back.final_state, x0, atol=1e-9)
