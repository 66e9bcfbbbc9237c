"""Lagrangian models (Section 13.4) and differential games (Section 13.5) from Python, against
mathematics: conservation of energy, the two-link arm as a two-link planar chain, the structure of
M and C, the sphere constraint, closed-form game motions and the capture condition (13.206)."""

import math

import numpy as np
import pytest

import kinoplan as kp

ARM = dict(d1=1.2, l1=0.55, l2=0.4, m1=1.5, m2=0.8, I1=0.12, I2=0.05, gravity=9.81)
CHAIN3 = dict(
    link_lengths=[1.0, 0.8, 0.6],
    com_distances=[0.45, 0.35, 0.3],
    masses=[1.2, 0.9, 0.5],
    inertias=[0.08, 0.05, 0.02],
)


arm2 = kp.systems.PlanarArm  # short name for the error table below


def two_link_chain():
    return kp.systems.PlanarArm(
        [ARM["d1"], 0.7], [ARM["l1"], ARM["l2"]], [ARM["m1"], ARM["m2"]], [ARM["I1"], ARM["I2"]], ARM["gravity"]
    )


@pytest.mark.parametrize(
    "arm, x0",
    [
        (kp.systems.TwoLinkArm(**ARM), [0.4, 1.1, 2.0, -1.5]),
        (kp.systems.PlanarArm(**CHAIN3), [-0.3, 0.9, 0.4, 1.5, -2.0, 1.0]),
    ],
)
def test_arm_energy_is_conserved_without_torques(arm, x0):
    traj = kp.simulate(arm, x0, [(np.zeros(arm.action_dim), 5.0)], integrator="rk45", step=0.05, rtol=1e-11, atol=1e-12)
    energies = np.array([arm.energy(x) for x in traj.x])
    assert np.max(np.abs(energies - arm.energy(x0))) < 1e-8 * max(1.0, abs(arm.energy(x0)))
    # The motion is far from trivial: kinetic and potential energy trade places.
    assert np.ptp([arm.kinetic_energy(x) for x in traj.x]) > 1.0


def test_constant_torques_do_work_u_dot_dq():
    # dE/dt = q' . u, so under constant u: E(T) - E(0) = u . (q(T) - q(0)) with angles unwrapped.
    arm = kp.systems.TwoLinkArm(**ARM)
    u = np.array([1.5, -0.7])
    x0 = [0.4, 1.1, 2.0, -1.5]
    traj = kp.simulate(arm, x0, [(u, 3.0)], integrator="rk45", step=0.05, rtol=1e-11, atol=1e-12)
    travelled = np.unwrap(traj.x[:, :2], axis=0)
    work = u @ (travelled[-1] - travelled[0])
    assert arm.energy(traj.final_state) - arm.energy(x0) == pytest.approx(work, abs=1e-7 * max(1.0, abs(work)))


def test_planar_arm_with_two_links_is_the_two_link_arm():
    arm, chain = kp.systems.TwoLinkArm(**ARM), two_link_chain()
    rng = np.random.default_rng(5)
    for _ in range(10):
        x = rng.uniform(-math.pi, math.pi, 4)
        u = rng.uniform(-5, 5, 2)
        q, qdot = x[:2], x[2:]
        np.testing.assert_allclose(chain.f(x, u), arm.f(x, u), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(chain.mass_matrix(q), arm.mass_matrix(q), rtol=1e-13)
        np.testing.assert_allclose(chain.coriolis(q, qdot), arm.coriolis(q, qdot), rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(chain.gravity(q), arm.gravity(q), rtol=1e-13, atol=1e-13)
        assert chain.energy(x) == pytest.approx(arm.energy(x), rel=1e-13)
    assert chain.state_names == arm.state_names == ["theta1", "theta2", "theta1_dot", "theta2_dot"]
    assert chain.angle_mask == [True, True, False, False]


def test_two_link_coriolis_matches_the_corrected_example():
    # C = -r [[theta2', theta1' + theta2'], [-theta1', 0]], r = m2 d1 l2 sin theta2 (SEED-NOTES).
    arm = kp.systems.TwoLinkArm(**ARM)
    q, qdot = np.array([0.3, -1.1]), np.array([0.7, -0.4])
    r = ARM["m2"] * ARM["d1"] * ARM["l2"] * math.sin(q[1])
    expected = -r * np.array([[qdot[1], qdot[0] + qdot[1]], [-qdot[0], 0.0]])
    np.testing.assert_allclose(arm.coriolis(q, qdot), expected, rtol=1e-14, atol=1e-15)


def test_mass_matrix_structure_of_a_five_link_chain():
    chain = kp.systems.PlanarArm([1.0, 0.9, 0.8, 0.7, 0.6], [0.4] * 5, [1.0, 1.1, 1.2, 1.3, 1.4], [0.05] * 5)
    rng = np.random.default_rng(9)
    q, qdot = rng.uniform(-math.pi, math.pi, 5), rng.uniform(-2, 2, 5)
    m = chain.mass_matrix(q)
    np.testing.assert_allclose(m, m.T, atol=1e-14)
    assert np.linalg.eigvalsh(m).min() > 0
    # Mdot (by central differences along q') - 2 C is skew-symmetric.
    h = 1e-5
    mdot = (chain.mass_matrix(q + h * qdot) - chain.mass_matrix(q - h * qdot)) / (2 * h)
    n = mdot - 2 * chain.coriolis(q, qdot)
    assert np.max(np.abs(n + n.T)) < 1e-7 * max(1.0, np.max(np.abs(m)))
    # dM/dq_i in closed form against central differences.
    for i in range(5):
        e = np.eye(5)[i]
        fd = (chain.mass_matrix(q + h * e) - chain.mass_matrix(q - h * e)) / (2 * h)
        np.testing.assert_allclose(chain.mass_matrix_derivative(q, i), fd, atol=1e-8 * np.max(np.abs(m)))


def test_sphere_particle_follows_a_great_circle():
    particle = kp.systems.SphereParticle()  # m = 2, no gravity (Example 13.14)
    q0 = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    v0 = np.array([0.3, -0.4, 1.1])
    v0 -= (v0 @ q0) * q0
    traj = kp.simulate(particle, np.concatenate([q0, v0]), [([0, 0, 0], 6.0)], integrator="rk45", step=0.05,
                       rtol=1e-11, atol=1e-12)
    q, qdot = traj.x[:, :3], traj.x[:, 3:]
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1)) < 1e-9
    assert np.max(np.abs(np.sum(q * qdot, axis=1))) < 1e-9
    w = np.linalg.norm(v0)
    expected = np.outer(np.cos(w * traj.t), q0) + np.outer(np.sin(w * traj.t), v0 / w)
    assert np.max(np.abs(q - expected)) < 1e-8
    x0 = traj.x[0]
    assert particle.multiplier(x0, [0, 0, 0]) == pytest.approx(v0 @ v0)  # m |q'|^2 / 2 with m = 2
    np.testing.assert_allclose(particle.constraint_jacobian(q0), 2 * q0)
    np.testing.assert_allclose(particle.mass_matrix(q0), 2 * np.eye(3))


@pytest.mark.parametrize(
    "build, match",
    [
        (lambda: kp.systems.TwoLinkArm(d1=-1.0), "d1 must be positive"),
        (lambda: kp.systems.TwoLinkArm(l1=-0.2), "l1 must be non-negative"),
        (lambda: kp.systems.TwoLinkArm(m2=-1.0), "m2 must be positive"),
        (lambda: kp.systems.TwoLinkArm(I1=-0.1), "I1 must be non-negative"),
        (lambda: kp.systems.TwoLinkArm(max_torque=0.0), "max_torque must be positive"),
        (lambda: arm2([1.0, -1.0], [0.5, 0.5], [1, 1], [0.1, 0.1]), r"link_lengths\[1\] must be positive"),
        (lambda: arm2([1.0, 1.0], [0.5, 0.5], [1, -1], [0.1, 0.1]), r"masses\[1\] must be positive"),
        (lambda: arm2([1.0, 1.0], [-0.5, 0.5], [1, 1], [0.1, 0.1]), r"com_distances\[0\] must be non-negative"),
        (lambda: arm2([1.0, 1.0], [0.5], [1, 1], [0.1, 0.1]), "com_distances has 1 entries, expected 2"),
        (lambda: arm2([1.0, 1.0], [0.5, 0.5], [1, 1], [0.1]), "inertias has 1 entries, expected 2"),
        (lambda: arm2([1.0] * 9, [0.5] * 9, [1] * 9, [0.1] * 9), "link_lengths must have between 1 and 8"),
        (lambda: kp.systems.PlanarArm([], [], [], []), "link_lengths must have between 1 and 8"),
        (lambda: kp.systems.SphereParticle(mass=0.0), "mass must be positive"),
        (lambda: kp.systems.TwoLinkArm().mass_matrix([0.0]), "q has dimension 1, expected 2"),
        (lambda: kp.systems.TwoLinkArm().energy([0.0, math.nan, 0, 0]), "x must be finite"),
        (lambda: kp.games.HomicidalChauffeur(evader_speed=2.0), "evader_speed must be below pursuer_speed"),
        (lambda: kp.games.HomicidalChauffeur(max_steer=2.0), r"max_steer must lie in \(0, pi/2\)"),
        (lambda: kp.games.HomicidalChauffeur(capture_radius=-1.0), "capture_radius must be positive"),
        (lambda: kp.games.TwoCars(wheelbase2=0.0), "wheelbase2 must be positive"),
        (lambda: kp.games.DisturbedCar(max_steer=1.0, max_disturbance=0.6), "max_steer \\+ max_disturbance"),
        (lambda: kp.games.HomicidalChauffeur().with_fixed_opponent([7.0]), "v lies outside"),
        (lambda: kp.games.TwoCars().with_fixed_player([0.0, 1.0]), "u lies outside"),
        (lambda: kp.games.TwoCars().f([0] * 6, [0, 0], [0]), "v has dimension 1, expected 2"),
    ],
)
def test_value_errors_name_the_parameter(build, match):
    with pytest.raises(ValueError, match=match):
        build()


def test_homicidal_chauffeur_closed_form_and_capture():
    game = kp.games.HomicidalChauffeur(pursuer_speed=1.0, evader_speed=0.4, wheelbase=0.8, max_steer=0.6,
                                       capture_radius=0.25)
    assert game.state_names == ["x1", "y1", "theta1", "x2", "y2"]
    assert game.action_names == ["u_phi"] and game.opponent_action_names == ["theta2"]
    np.testing.assert_allclose(game.action_lower, [-0.6])
    np.testing.assert_allclose(game.opponent_action_upper, [2 * math.pi])
    assert game.angle_mask == [False, False, True, False, False]
    # (13.205) at one state.
    x = np.array([0.5, -1.0, 0.3, 2.0, 1.0])
    np.testing.assert_allclose(
        game.f(x, [0.4], [2.2]),
        [math.cos(0.3), math.sin(0.3), math.tan(0.4) / 0.8, 0.4 * math.cos(2.2), 0.4 * math.sin(2.2)],
        rtol=1e-14,
    )
    # A turning pursuer drives the circle of radius L / tan(u); the evader a straight line.
    system = game.with_fixed_opponent([2.2])
    assert system.action_names == ["u_phi"]
    final = kp.simulate(system, x, [([0.4], 4.0)], integrator="rk45", step=0.1, rtol=1e-11, atol=1e-13).final_state
    omega = math.tan(0.4) / 0.8
    theta = 0.3 + omega * 4.0
    np.testing.assert_allclose(
        final[:2], [0.5 + (math.sin(theta) - math.sin(0.3)) / omega, -1.0 - (math.cos(theta) - math.cos(0.3)) / omega],
        atol=1e-9,
    )
    np.testing.assert_allclose(final[3:], [2.0 + 1.6 * math.cos(2.2), 1.0 + 1.6 * math.sin(2.2)], atol=1e-9)
    # Head-on chase along +x from 3 apart: the distance 3 - 0.6 t drops below 0.25 at t* = 2.75 / 0.6.
    chase = game.with_fixed_opponent([0.0])
    t_star = 2.75 / 0.6
    before = kp.simulate(chase, [0, 0, 0, 3, 0], [([0.0], t_star - 1e-6)], step=0.01).final_state
    after = kp.simulate(chase, [0, 0, 0, 3, 0], [([0.0], t_star + 1e-6)], step=0.01).final_state
    assert not game.captured(before) and game.captured(after)
    assert not game.captured([1.0, 2.0, 0.7, 1.15, 2.2])  # distance exactly 0.25: strict (13.206)
    np.testing.assert_allclose(game.pursuer_frame([1.0, 1.0, math.pi / 2, 1.0, 3.0]), [2.0, 0.0], atol=1e-15)


def test_two_cars_swap_symmetry_and_dubins_bounds():
    game = kp.games.TwoCars(wheelbase1=0.7, wheelbase2=1.3, max_speed1=1.0, max_speed2=2.0, max_steer1=0.5,
                            max_steer2=0.3)
    swapped = kp.games.TwoCars(wheelbase1=1.3, wheelbase2=0.7, max_speed1=2.0, max_speed2=1.0, max_steer1=0.3,
                               max_steer2=0.5)
    x = np.array([0.1, 0.2, 0.3, -1.0, 2.0, -2.5])
    u, v = np.array([0.9, -0.45]), np.array([-1.5, 0.25])
    xdot = game.f(x, u, v)
    np.testing.assert_allclose(swapped.f(np.r_[x[3:], x[:3]], v, u), np.r_[xdot[3:], xdot[:3]], rtol=1e-15)
    np.testing.assert_allclose(xdot[2], 0.9 * math.tan(-0.45) / 0.7, rtol=1e-14)
    dubins = kp.games.TwoCars(dubins=True)
    np.testing.assert_allclose(dubins.action_lower, [1.0, -0.5])
    np.testing.assert_allclose(dubins.action_upper, [1.0, 0.5])
    evader = game.with_fixed_player(u)
    assert evader.action_names == ["v_s", "v_phi"]
    a = kp.simulate(evader, x, [(v, 1.0)], integrator="rk4", step=0.01).final_state
    b = kp.simulate(game.with_fixed_opponent(v), x, [(u, 1.0)], integrator="rk4", step=0.01).final_state
    np.testing.assert_allclose(a, b, atol=1e-14)


def test_disturbed_car_adds_nature_to_the_steering():
    car = kp.games.DisturbedCar(wheelbase=0.9, max_speed=1.0, max_steer=0.6, max_disturbance=0.3)
    assert car.opponent_action_names == ["gamma"]
    np.testing.assert_allclose(car.opponent_action_lower, [-0.3])
    x = [0.2, -0.4, 0.8]
    np.testing.assert_allclose(
        car.f(x, [0.8, 0.4], [-0.25]), [0.8 * math.cos(0.8), 0.8 * math.sin(0.8), 0.8 / 0.9 * math.tan(0.15)],
        rtol=1e-14,
    )
    # The heading rate grows with gamma: the extreme disturbances bound the forward projection.
    rates = [car.f(x, [0.8, 0.4], [g])[2] for g in np.linspace(-0.3, 0.3, 7)]
    assert np.all(np.diff(rates) > 0)
