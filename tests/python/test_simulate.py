"""kp.simulate against mathematics: closed forms, convergence orders, conservation, reversal."""

import math

import numpy as np
import pytest

import kinoplan as kp


def test_package_is_installed_not_source():
    assert "site-packages" in kp.__file__
    assert kp.__version__.count(".") == 2


def test_system_surfaces():
    car = kp.systems.Unicycle()
    assert (car.state_dim, car.action_dim) == (3, 2)
    assert car.state_names == ["x", "y", "theta"]
    assert car.action_names == ["u_s", "u_omega"]
    np.testing.assert_array_equal(car.action_lower, [-1, -1])
    np.testing.assert_array_equal(car.action_upper, [1, 1])
    assert car.angle_mask == [False, False, True]
    np.testing.assert_allclose(car.f([0, 0, math.pi / 2], [1.0, 0.3]), [0, 1, 0.3], atol=1e-15)
    pend = kp.systems.Pendulum(length=2.0, mass=3.0, gravity=9.81, drag=0.5)
    assert pend.state_names == ["theta", "theta_dot"]
    # (13.65): theta'' = -(g/L) sin theta - (k/m) theta' + u / (m L)
    np.testing.assert_allclose(
        pend.f([0.3, 0.2], [1.5]), [0.2, -(9.81 / 2) * math.sin(0.3) - (0.5 / 3) * 0.2 + 1.5 / 6]
    )
    chain = kp.systems.Integrators(3, 2)
    assert chain.state_dim == 6 and chain.action_dim == 2
    assert chain.state_names == ["q1", "q2", "q1_dot", "q2_dot", "q1_ddot", "q2_ddot"]


def test_unicycle_arc_closed_form():
    car = kp.systems.Unicycle()
    traj = kp.simulate(car, [1.0, 2.0, 0.3], [([1.0, 0.5], 4.0)], integrator="rk4", step=0.01)
    assert traj.t.shape == (401,) and traj.x.shape == (401, 3) and traj.u.shape == (401, 2)
    theta = 0.3 + 0.5 * 4.0
    exact = [1 + 2 * (math.sin(theta) - math.sin(0.3)), 2 - 2 * (math.cos(theta) - math.cos(0.3)), theta]
    np.testing.assert_allclose(traj.final_state, exact, atol=1e-10)
    centre = np.array([1 - 2 * math.sin(0.3), 2 + 2 * math.cos(0.3)])
    np.testing.assert_allclose(np.linalg.norm(traj.x[:, :2] - centre, axis=1), 2.0, rtol=1e-10)


def _pendulum_final(integrator, step, **kw):
    pend = kp.systems.Pendulum()
    return kp.simulate(pend, [1.0, 0.0], [([0.0], 2.0)], integrator=integrator, step=step, **kw).final_state


def test_convergence_orders_on_the_pendulum():
    reference = _pendulum_final("cvode", 0.1, rtol=1e-13, atol=1e-15)
    euler = [np.linalg.norm(_pendulum_final("euler", h) - reference) for h in (0.002, 0.001)]
    rk4 = [np.linalg.norm(_pendulum_final("rk4", h) - reference) for h in (0.02, 0.01)]
    assert euler[0] / euler[1] == pytest.approx(2.0, rel=0.05)
    assert rk4[0] / rk4[1] == pytest.approx(16.0, rel=0.05)
    assert np.linalg.norm(_pendulum_final("rk45", 0.1, rtol=1e-9, atol=1e-11) - reference) < 1e-7


def test_exact_double_integrator():
    chain = kp.systems.Integrators(2, 1, u_max=2.0)
    traj = kp.simulate(chain, [0.4, -0.2], [([0.7], 3.0), ([-2.0], 0.5)], integrator="exact", step=0.1)
    q, v = 0.4, -0.2
    for u, d in ((0.7, 3.0), (-2.0, 0.5)):
        q, v = q + v * d + u * d * d / 2, v + u * d
    np.testing.assert_allclose(traj.final_state, [q, v], atol=1e-12, rtol=0)
    np.testing.assert_allclose(chain.A, [[0, 1], [0, 0]])
    np.testing.assert_allclose(chain.B, [[0], [1]])


def test_triple_integrator_rk4_exact_euler_first_order():
    chain = kp.systems.Integrators(3)
    x0, u, T = [1.0, 0.5, -0.3], 0.7, 3.0
    exact = [1 + 0.5 * T - 0.3 * T**2 / 2 + u * T**3 / 6, 0.5 - 0.3 * T + u * T**2 / 2, -0.3 + u * T]
    rk4 = kp.simulate(chain, x0, [([u], T)], integrator="rk4", step=0.01).final_state
    np.testing.assert_allclose(rk4, exact, atol=1e-12)
    e1 = np.linalg.norm(kp.simulate(chain, x0, [([u], T)], integrator="euler", step=0.01).final_state - exact)
    e2 = np.linalg.norm(kp.simulate(chain, x0, [([u], T)], integrator="euler", step=0.005).final_state - exact)
    assert e1 / e2 == pytest.approx(2.0, rel=0.02)


@pytest.mark.parametrize("integrator", ["rk4", "rk45", "cvode"])
def test_forward_then_reverse_returns_to_start(integrator):
    car = kp.systems.Unicycle(max_speed=2.0, max_turn_rate=2.0)
    controls = [([1.0, 0.8], 1.2), ([-0.5, -2.0], 0.9), ([2.0, 0.0], 0.4)]
    x0 = np.array([0.2, -0.4, 3.0])
    forward = kp.simulate(car, x0, controls, integrator=integrator, step=0.001, rtol=1e-11, atol=1e-13)
    backward = kp.simulate(
        car, forward.final_state, controls[::-1], integrator=integrator, step=0.001, reverse=True,
        rtol=1e-11, atol=1e-13,
    )
    assert backward.t[-1] == pytest.approx(-2.5)
    assert np.all(np.diff(backward.t) < 0)
    diff = backward.final_state - x0
    diff[2] = (diff[2] + math.pi) % (2 * math.pi) - math.pi
    assert np.linalg.norm(diff) < 1e-7


def test_angles_wrap():
    car = kp.systems.Unicycle()
    traj = kp.simulate(car, [0, 0, 0], [([0.0, 1.0], 10.0)], step=0.05)
    assert np.all(traj.x[:, 2] > -math.pi) and np.all(traj.x[:, 2] <= math.pi)
    assert traj.final_state[2] == pytest.approx(10.0 - 4 * math.pi)


def test_pendulum_energy_conserved():
    pend = kp.systems.Pendulum()
    traj = kp.simulate(pend, [2.5, 0.3], [([0.0], 10.0)], integrator="rk4", step=0.001)
    energies = np.array([pend.energy(x) for x in traj.x])
    assert np.max(np.abs(energies - energies[0])) < 1e-8


def test_per_sample_actions():
    car = kp.systems.Unicycle()
    traj = kp.simulate(car, [0, 0, 0], [([1.0, 0.0], 0.5), ([0.0, 1.0], 0.5)], step=0.1)
    assert len(traj) == 11
    np.testing.assert_allclose(traj.t, np.linspace(0, 1, 11), atol=1e-12)
    np.testing.assert_array_equal(traj.u[:5], [[1.0, 0.0]] * 5)
    np.testing.assert_array_equal(traj.u[5:], [[0.0, 1.0]] * 6)
