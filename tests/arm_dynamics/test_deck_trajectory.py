"""DeckTrajectory: exact stamps, quintic Hermite between neighbours at its stated accuracy."""

import numpy as np
import pytest
from shipsim_common.rotations import angular_acceleration, angular_velocity

from arm_deck_samples import deck_sample
from arm_dynamics_pkg.deck_trajectory import DeckTrajectory
from shipsim_common.rotations import rpy_rates

OMEGA = 2.0  # rad/s, the highest frequency of the test motion
AMPLITUDE = np.array([1.5, 0.8, 2.0, 0.1, 0.05, 0.3])  # surge, sway, heave [m], roll, pitch, yaw [rad]
PHASE = np.array([0.1, 0.7, 1.3, 0.4, 2.0, 0.9])


def analytic(t):
    """A deck in six harmonics at OMEGA (and OMEGA/2 on yaw to add a second frequency)."""
    w = np.array([OMEGA] * 5 + [OMEGA / 2])
    x = AMPLITUDE * np.sin(w * t + PHASE)
    xd = AMPLITUDE * w * np.cos(w * t + PHASE)
    xdd = -AMPLITUDE * w**2 * np.sin(w * t + PHASE)
    rpy, rates, accs = x[3:], xd[3:], xdd[3:]
    return deck_sample(
        position=x[:3],
        orientation_rpy=rpy,
        linear_velocity=xd[:3],
        angular_velocity=angular_velocity(rpy, rates),
        linear_acceleration=xdd[:3],
        angular_acceleration=angular_acceleration(rpy, rates, accs),
    ), rates


def _filled(h_ns, count):
    buffer = DeckTrajectory()
    for k in range(count):
        buffer.add(k * h_ns, analytic(k * h_ns * 1e-9)[0])
    return buffer


def test_exact_stamp_returns_the_sample_itself_and_keeps_the_first():
    buffer = DeckTrajectory()
    first, second = analytic(0.02)[0], analytic(0.5)[0]
    assert buffer.add(20_000_000, first) and not buffer.add(20_000_000, second)
    assert buffer.sample(20_000_000) is first


def test_interpolation_within_the_stated_hermite_bound():
    h = 0.1
    buffer = _filled(int(h * 1e9), 30)
    value_bound = (OMEGA * h) ** 6 / 46080  # module doc: A (w h)^6 / 46080
    worst_value, worst_rate = 0.0, 0.0
    for t in np.arange(0.013, 2.8, 0.0371):
        got = buffer.sample(int(round(t * 1e9)))
        want, _ = analytic(round(t * 1e9) * 1e-9)
        worst_value = max(
            worst_value,
            np.max(np.abs(got.position - want.position) / AMPLITUDE[:3]),
            np.max(np.abs(got.orientation_rpy - want.orientation_rpy) / AMPLITUDE[3:]),
        )
        worst_rate = max(
            worst_rate,
            np.max(np.abs(got.linear_velocity - want.linear_velocity) / (AMPLITUDE[:3] * OMEGA)),
            np.max(np.abs(got.angular_velocity - want.angular_velocity)) / (AMPLITUDE[3:].max() * OMEGA),
        )
        accel_error = np.max(
            np.abs(got.linear_acceleration - want.linear_acceleration) / (AMPLITUDE[:3] * OMEGA**2)
        )
        assert accel_error < (OMEGA * h) ** 4 / 100  # two orders of h below the value
    print(f"value {worst_value:.2e} (bound {value_bound:.2e}), rate {worst_rate:.2e}")
    assert worst_value <= value_bound
    assert worst_rate <= 10 * (OMEGA * h) ** 5 / 46080
    assert worst_value > value_bound / 100  # the bound is tight enough to mean something


def test_yaw_across_plus_minus_pi():
    buffer = DeckTrajectory()
    rate = 0.5
    for k, yaw in enumerate([np.pi - 0.02, -np.pi + 0.03]):
        buffer.add(k * 100_000_000, deck_sample(orientation_rpy=[0, 0, yaw], angular_velocity=[0, 0, rate]))
    mid = buffer.sample(50_000_000)
    assert abs(abs(mid.orientation_rpy[2]) - np.pi) < 0.03 and abs(mid.angular_velocity[2] - rate) < 1e-3


def test_rpy_rates_invert_the_attitude_kinematics():
    rng = np.random.default_rng(5)
    for _ in range(20):
        rpy, rates, accs = rng.uniform(-0.6, 0.6, 3), rng.normal(size=3), rng.normal(size=3)
        got_rates, got_accs = rpy_rates(
            rpy, angular_velocity(rpy, rates), angular_acceleration(rpy, rates, accs)
        )
        assert np.allclose(got_rates, rates, atol=1e-13) and np.allclose(got_accs, accs, atol=1e-12)


def test_covers_lookup_error_and_discard():
    buffer = _filled(10, 5)  # stamps 0, 10, ..., 40 ns
    assert buffer.covers(0) and buffer.covers(35) and buffer.covers(40)
    assert not buffer.covers(41) and not buffer.covers(-1)
    with pytest.raises(LookupError, match="no deck motion at 41 ns"):
        buffer.sample(41)
    buffer.discard_before(25)
    assert len(buffer) == 3 and buffer.covers(25) and not buffer.covers(15)
    assert buffer.newest_ns == 40


def test_discard_before_the_first_stamp_keeps_everything():
    buffer = DeckTrajectory()
    for stamp, x in ((10, 0.0), (20, 1.0), (30, 2.0)):
        buffer.add(stamp, deck_sample(position=(x, 0, 0)))
    buffer.discard_before(5)
    assert len(buffer) == 3 and buffer.covers(15)
    assert buffer.sample(15).position[0] == pytest.approx(0.5, abs=1e-12)  # midway, the samples at rest


def test_the_float_hermite_has_the_bits_of_the_array_expression():
    """_hermite runs on plain floats for speed; the same IEEE operations in the same order
    as the elementwise numpy expression give the same bits (every existing run unchanged)."""
    from arm_dynamics_pkg.deck_trajectory import _hermite

    def array_hermite(value0, rate0, acc0, value1, rate1, acc1, h, s):
        c1, c2 = h * rate0, 0.5 * h * h * acc0
        f = value1 - value0 - c1 - c2
        d = h * rate1 - c1 - 2.0 * c2
        a = h * h * acc1 - 2.0 * c2
        c3, c4, c5 = 10.0 * f - 4.0 * d + 0.5 * a, -15.0 * f + 7.0 * d - a, 6.0 * f - 3.0 * d + 0.5 * a
        value = value0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        rate = (c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))) / h
        acc = (2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))) / (h * h)
        return value, rate, acc

    rng = np.random.default_rng(5)
    for _ in range(2000):
        args = [rng.normal(size=3) * 10 ** rng.uniform(-3, 3) for _ in range(6)]
        h, s = 10 ** rng.uniform(-4, -1), rng.uniform()
        for ours, reference in zip(_hermite(*args, h, s), array_hermite(*args, h, s)):
            assert np.array_equal(ours, reference)
