"""Bad input raises ValueError / TypeError naming the argument, with the C++ message."""

import math

import pytest

import kinoplan as kp

car = kp.systems.Unicycle()
ok = [([0.5, 0.1], 1.0)]


def _simulate_with(**overrides):
    args = dict(system=car, x0=[0, 0, 0], controls=ok)
    args.update(overrides)
    return kp.simulate(**args)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(x0=[0, 0]), "x0 has dimension 2, expected 3"),
        (dict(x0=[0, math.nan, 0]), "x0 must be finite"),
        (dict(x0=[0, math.inf, 0]), "x0 must be finite"),
        (dict(step=-0.1), "step must be positive"),
        (dict(step=0.0), "step must be positive"),
        (dict(step=math.nan), "step must be positive"),
        (dict(integrator="midpoint"), "integrator must be one of"),
        (dict(integrator="exact"), "needs a linear system"),
        (dict(controls=[([0.5, 0.1], 0.0)]), r"controls\[0\].duration must be positive"),
        (dict(controls=[([0.5, 0.1], -1.0)]), r"controls\[0\].duration must be positive"),
        (dict(controls=[([0.5, 0.1], math.inf)]), r"controls\[0\].duration must be positive"),
        (dict(controls=[([0.5, math.nan], 1.0)]), r"controls\[0\].u must be finite"),
        (dict(controls=[([0.5], 1.0)]), r"controls\[0\].u has dimension 1, expected 2"),
        (dict(controls=ok + [([5.0, 0.0], 1.0)]), r"controls\[1\].u lies outside the action set"),
        (dict(rtol=-1.0, integrator="rk45"), "rtol must be positive"),
        (dict(atol=0.0, integrator="cvode"), "atol must be positive"),
    ],
)
def test_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        _simulate_with(**kwargs)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(system="car"), "system must be a kinoplan system"),
        (dict(controls=5), "controls must be a list"),
        (dict(controls=[(1.0,)]), r"controls\[0\] must be a \(u, duration\) pair"),
        (dict(controls=[([0.5, 0.1], "1")]), r"controls\[0\].duration must be a number"),
        (dict(step="0.1"), "step must be a number"),
        (dict(integrator=3), "integrator must be a string"),
    ],
)
def test_type_errors(kwargs, match):
    with pytest.raises(TypeError, match=match):
        _simulate_with(**kwargs)


@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: kp.systems.Pendulum(length=-1.0), "length must be positive"),
        (lambda: kp.systems.Pendulum(mass=0.0), "mass must be positive"),
        (lambda: kp.systems.Pendulum(drag=-0.1), "drag must be non-negative"),
        (lambda: kp.systems.Pendulum(gravity=math.nan), "gravity must be non-negative"),
        (lambda: kp.systems.Unicycle(max_speed=0.0), "max_speed must be positive"),
        (lambda: kp.systems.Integrators(0), "order must be at least 1"),
        (lambda: kp.systems.Integrators(2, 0), "dim must be at least 1"),
        (lambda: kp.systems.Integrators(2, 1, u_max=-1.0), "u_max must be positive"),
    ],
)
def test_bad_parameters(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_f_checks_dimensions():
    with pytest.raises(ValueError, match="x has dimension 2, expected 3"):
        car.f([0, 0], [0, 0])
    with pytest.raises(ValueError, match="u must be finite"):
        car.f([0, 0, 0], [0, math.nan])


def test_large_chain_uses_runtime_sizes():
    chain = kp.systems.Integrators(5, 4)
    traj = kp.simulate(chain, [0.0] * 20, [([1.0] * 4, 1.0)], integrator="exact", step=0.5)
    # q^(5) = u = 1 from rest: q = t^5 / 5! after one second
    assert traj.final_state[0] == pytest.approx(1 / 120, rel=1e-12)
