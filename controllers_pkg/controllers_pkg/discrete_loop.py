"""The exact discrete joint loop: the arm linearised at the setpoint under a zero-order
hold, the PD(+I) law as the controller runs it, and the computation delay; its margins
and the repetitive learning condition.

More in docs/controllers.md (controllers_pkg.discrete_loop).
"""

from dataclasses import dataclass

import numpy as np
from arm_dynamics_pkg.simulator_parameters import DEFAULT_COMMAND_DELAY_STEPS
from scipy.linalg import expm
from scipy.optimize import brentq

# Steps between the state a command answers and the hold interval it acts over (the
# simulator's command_delay_steps): 1 is the command answering t_k acting over
# [t_k+1, t_k+2] (a real controller's computation delay), the simulator's default.
DESIGN_DELAY_STEPS = DEFAULT_COMMAND_DELAY_STEPS
# Margins beyond this are reported as inf [dB].
MARGIN_CEILING_DB = 60.0
_GRID_POINTS = 1000


@dataclass(frozen=True)
class DiscreteMargins:
    """One loop's margins on the exact discrete model (a joint's with the others closed,
    or the MIMO loop's for the same change on every joint)."""

    phase_margin: float  # [deg], the smallest over the gain crossings
    crossover_frequency: float  # [rad/s] where it is
    upper_gain_margin: float  # [dB] gain increase to instability, inf when none
    upper_frequency: float  # [rad/s], nan when none
    lower_gain_margin: float  # [dB] gain reduction to instability (open-loop unstable loops), inf when none
    lower_frequency: float  # [rad/s], nan when none
    delay_margin: float  # [s] added delay to instability
    spectral_radius: float  # of the closed loop as designed (< 1: stable)

    @property
    def gain_margin(self):
        """The smaller of the upper and lower gain margins [dB]."""
        return min(self.upper_gain_margin, self.lower_gain_margin)

    @property
    def phase_crossover_frequency(self):
        """Where the smaller gain margin is [rad/s]."""
        if self.upper_gain_margin <= self.lower_gain_margin:
            return self.upper_frequency
        return self.lower_frequency

    def limiting(self, phase_margin_bound, gain_margin_bound):
        """The name of the margin nearest its bound, as a fraction of the bound: 'phase',
        'upper gain' or 'lower gain'."""
        ratios = {
            "phase": self.phase_margin / phase_margin_bound,
            "upper gain": self.upper_gain_margin / max(gain_margin_bound, 1.0),
            "lower gain": self.lower_gain_margin / max(gain_margin_bound, 1.0),
        }
        return min(ratios, key=ratios.get)


def zoh_plant(mass, gravity_stiffness, dt):
    """(Φ, Γ): x = [q, v] of M q'' + K_g q = u over one hold interval, u constant."""
    n = len(mass)
    inverse = np.linalg.inv(mass)
    continuous = np.zeros((3 * n, 3 * n))
    continuous[:n, n : 2 * n] = np.eye(n)
    continuous[n : 2 * n, :n] = -inverse @ gravity_stiffness
    continuous[n : 2 * n, 2 * n :] = inverse
    step = expm(continuous * dt)
    return step[: 2 * n, : 2 * n], step[: 2 * n, 2 * n :]


class DiscreteLoop:
    """The sampled joint loop about the setpoint (deviations; G(q*) cancels).

    The controller at step k: u_k = −(K_p + T K_i) q_k − K_d v_k + K_i s_{k−1},
    s_k = s_{k−1} − T q_k (the law's integral, updated before use), acting on the plant
    from step k + delay_steps.
    """

    def __init__(self, mass, gravity_stiffness, gains, dt, delay_steps=DESIGN_DELAY_STEPS):
        self.mass = np.asarray(mass, dtype=float)
        self.gravity_stiffness = np.asarray(gravity_stiffness, dtype=float)
        self.gains, self.dt, self.delay_steps = gains, dt, int(delay_steps)
        self.n = len(self.mass)
        self.phi, self.gamma = zoh_plant(self.mass, self.gravity_stiffness, dt)
        self.integrating = bool(np.any(gains.integral))
        # A pole at z = 1 (the integrator, or a joint without gravity stiffness): no ω = 0 end point.
        self._pole_at_one = self.integrating or bool(np.min(abs(np.linalg.eigvals(self.phi) - 1.0)) < 1e-8)
        n = self.n
        self.feedback = -np.hstack([gains.stiffness + dt * gains.integral, gains.damping])  # F: u from x
        self.integral_gain = gains.integral  # G: u from s_{k−1}
        self.integral_input = np.hstack([-dt * np.eye(n), np.zeros((n, n))])  # H: s_k − s_{k−1} from x

    def closed_loop_matrix(self, scale=None, extra_delay_steps=0):
        """The closed loop's state matrix; `scale` (n,) multiplies each joint's command."""
        n, d = self.n, self.delay_steps + int(extra_delay_steps)
        scale = np.ones(n) if scale is None else np.asarray(scale, dtype=float)
        feedback = scale[:, None] * self.feedback
        integral = scale[:, None] * self.integral_gain
        s = n if self.integrating else 0
        size = 2 * n + s + n * d
        a = np.zeros((size, size))
        # command rows of u_k in terms of the state [x_k, s_{k−1}, u_{k−1}, …, u_{k−d}]
        command = np.zeros((n, size))
        command[:, : 2 * n] = feedback
        if s:
            command[:, 2 * n : 2 * n + s] = integral
        if d == 0:
            a[: 2 * n] = self.gamma @ command
            a[: 2 * n, : 2 * n] += self.phi
        else:
            a[: 2 * n, : 2 * n] = self.phi
            a[: 2 * n, size - n :] = self.gamma  # u_{k−d}
            first = 2 * n + s
            a[first : first + n] = command
            for j in range(1, d):
                a[first + j * n : first + (j + 1) * n, first + (j - 1) * n : first + j * n] = np.eye(n)
        if s:
            a[2 * n : 2 * n + s, : 2 * n] = self.integral_input
            a[2 * n : 2 * n + s, 2 * n : 2 * n + s] = np.eye(n)
        return a

    def spectral_radius(self, scale=None, extra_delay_steps=0):
        return float(max(abs(np.linalg.eigvals(self.closed_loop_matrix(scale, extra_delay_steps)))))

    def _plant(self, z):
        """(zI − Φ)^{−1} Γ z^{−d} at the points z (m,): (m, 2n, n)."""
        z = np.asarray(z, dtype=complex)
        eye = np.eye(2 * self.n)
        resolvent = np.linalg.solve(z[:, None, None] * eye[None] - self.phi[None], self.gamma[None])
        return resolvent * (z ** (-self.delay_steps))[:, None, None]

    def _controller(self, z):
        """K(z) (m, n, 2n): u = K x, the integral's s_{k−1} = H x / (z − 1)."""
        z = np.asarray(z, dtype=complex)
        controller = np.broadcast_to(self.feedback, (len(z),) + self.feedback.shape).astype(complex)
        if self.integrating:
            controller = (
                controller + (self.integral_gain @ self.integral_input)[None] / (z - 1.0)[:, None, None]
            )
        return controller

    def loop(self, omega):
        """L(e^{jωT}) (m, n, n), broken at the plant input: det(I + L) = 0 on a closed-loop pole."""
        z = np.exp(1j * np.asarray(omega, dtype=float) * self.dt)
        return -self._controller(z) @ self._plant(z)

    def error_response(self, omega):
        """H(e^{jωT}) (m, n, n): the error e = q* − q is −H w for a torque w added to the command."""
        z = np.exp(1j * np.asarray(omega, dtype=float) * self.dt)
        plant = self._plant(z)
        closed = np.linalg.solve(np.eye(2 * self.n)[None] - plant @ self._controller(z), plant)
        return closed[:, : self.n]

    def grid(self):
        nyquist = np.pi / self.dt
        # ω = 0 is a real end point of the loop; with a pole at z = 1 it is approached instead.
        first = nyquist * 1e-7 if self._pole_at_one else 0.0
        return np.concatenate(
            ([first], np.logspace(np.log10(nyquist * 1e-5), np.log10(nyquist), _GRID_POINTS)[:-1], [nyquist])
        )

    def joint_transfer(self, joint, omega):
        from controllers_pkg.pd_design import joint_loop

        return joint_loop(self.loop(omega), joint)

    def joint_margins(self, joint):
        radius = self.spectral_radius()
        return _siso_margins(lambda w: self.joint_transfer(joint, np.atleast_1d(w)), self.grid(), radius)

    def mimo_margins(self):
        """Margins for the same gain, phase or delay change on every joint (characteristic loci)."""
        radius = self.spectral_radius()
        omega = self.grid()
        eigen = np.linalg.eigvals(self.loop(omega))
        upper, upper_w = self._uniform_gain_margin(+1)
        lower, lower_w = self._uniform_gain_margin(-1)
        # phase and delay: eigenvalues on the unit circle (sorted magnitudes are continuous)
        magnitudes = np.sort(np.abs(eigen), axis=1)
        phase_margin, w_c, delay = np.inf, np.nan, np.inf
        for column in range(magnitudes.shape[1]):
            log_mag = np.log(magnitudes[:, column])
            for i in np.nonzero(np.sign(log_mag[:-1]) != np.sign(log_mag[1:]))[0]:
                f = log_mag[i] / (log_mag[i] - log_mag[i + 1])
                w = omega[i] + f * (omega[i + 1] - omega[i])
                values = np.linalg.eigvals(self.loop([w])[0])
                value = values[np.argmin(abs(np.abs(values) - 1.0))]
                pm, theta = _phase_and_delay(value, w)
                if abs(pm) < abs(phase_margin):
                    phase_margin, w_c = pm, w
                delay = min(delay, theta)
        return DiscreteMargins(phase_margin, w_c, upper, upper_w, lower, lower_w, delay, radius)

    def _uniform_gain_margin(self, direction):
        """(dB, rad/s) of the smallest gain change by 10^(±dB/20) on every joint that makes
        the closed loop unstable: a 0.5 dB scan of the spectral radius, then bisection."""

        def radius(db):
            return self.spectral_radius(np.full(self.n, 10 ** (direction * db / 20)))

        previous = 0.0
        for db in np.arange(0.5, MARGIN_CEILING_DB + 0.5, 0.5):
            if radius(db) >= 1.0:
                low, high = previous, db
                while high - low > 1e-4:
                    middle = 0.5 * (low + high)
                    low, high = (middle, high) if radius(middle) < 1.0 else (low, middle)
                values = np.linalg.eigvals(
                    self.closed_loop_matrix(np.full(self.n, 10 ** (direction * high / 20)))
                )
                return float(0.5 * (low + high)), float(
                    abs(np.angle(values[np.argmax(abs(values))])) / self.dt
                )
            previous = db
        return np.inf, np.nan


def _phase_and_delay(value, w):
    """(phase margin [deg], delay margin [s]) of the loop value at a gain crossing w."""
    phase = np.angle(value)
    phase_margin = np.degrees((phase + np.pi) % (2 * np.pi))
    if phase_margin > 180.0:
        phase_margin -= 360.0
    delay = ((phase + np.pi) % (2 * np.pi)) / w if w > 0 else np.inf
    return float(phase_margin), float(delay)


def _to_db(factor):
    return float(20.0 * np.log10(factor)) if np.isfinite(factor) else np.inf


def _gain_margins(candidates):
    """(upper dB, at, lower dB, at) from the critical gains k (gain · L = −1) and their frequencies."""
    upper, upper_w, lower, lower_w = np.inf, np.nan, np.inf, np.nan
    for k, w in candidates:
        if k > 1.0 and _to_db(k) < upper:
            upper, upper_w = _to_db(k), w
        elif 0.0 < k < 1.0 and -_to_db(k) < lower:
            lower, lower_w = -_to_db(k), w
    upper = upper if upper <= MARGIN_CEILING_DB else np.inf
    lower = lower if lower <= MARGIN_CEILING_DB else np.inf
    return upper, upper_w if np.isfinite(upper) else np.nan, lower, lower_w if np.isfinite(lower) else np.nan


def _siso_margins(transfer, omega, radius):
    values = transfer(omega)
    candidates = []
    # −180° crossings: Im L changes sign where Re L < 0, and the real end points ω = 0, π/T.
    for end in (0, len(omega) - 1):
        if values[end].real < 0.0 and abs(values[end].imag) < 1e-3 * abs(values[end].real):
            candidates.append((-1.0 / values[end].real, 0.0 if end == 0 else omega[end]))
    imag = values.imag
    for i in np.nonzero(np.sign(imag[:-1]) * np.sign(imag[1:]) < 0)[0]:
        w = brentq(lambda x: transfer(x)[0].imag, omega[i], omega[i + 1], xtol=1e-12)
        value = transfer(w)[0]
        if value.real < 0.0:
            candidates.append((-1.0 / value.real, w))
    upper, upper_w, lower, lower_w = _gain_margins(candidates)
    log_mag = np.log(np.abs(values))
    phase_margin, w_c, delay = np.inf, np.nan, np.inf
    for i in np.nonzero(np.sign(log_mag[:-1]) * np.sign(log_mag[1:]) < 0)[0]:
        w = brentq(lambda x: np.log(np.abs(transfer(x)[0])), omega[i], omega[i + 1], xtol=1e-12)
        pm, theta = _phase_and_delay(transfer(w)[0], w)
        if abs(pm) < abs(phase_margin):
            phase_margin, w_c = pm, w
        delay = min(delay, theta)
    return DiscreteMargins(phase_margin, w_c, upper, upper_w, lower, lower_w, delay, radius)


def learning_filter_response(loop, learning_gain, omega):
    """B(e^{jωT}) (m, n, n) of the RLC memory: k_r [M (z − 2 + z⁻¹)/T² + K_d (z − z⁻¹)/(2T) + K_p + K_g]
    (repetitive_learning.RepetitiveMemory.set_learning_filter)."""
    z = np.exp(1j * np.asarray(omega, dtype=float) * loop.dt)[:, None, None]
    dt, gains = loop.dt, loop.gains
    return learning_gain * (
        loop.mass[None] * (z - 2.0 + 1.0 / z) / dt**2
        + gains.damping[None] * (z - 1.0 / z) / (2.0 * dt)
        + (gains.stiffness + loop.gravity_stiffness)[None]
    )


def q_filter_response(q_cutoff_hz, dt, omega):
    """The zero-phase q filter's (real) response at ω [rad/s]."""
    from controllers_pkg.repetitive_learning import q_filter_weights

    weights = q_filter_weights(q_cutoff_hz, dt)
    j = np.arange(len(weights)) - (len(weights) - 1) // 2
    return np.cos(np.outer(np.asarray(omega, dtype=float), j) * dt) @ weights


def learning_frequencies(dt, points=1000):
    """0 … π/T [rad/s]."""
    return np.linspace(0.0, np.pi / dt, points)


def learning_spectrum(loop, q_cutoff_hz, learning_gain, omega=None):
    """(ω, σ_max[Q(I − B·H)](ω)): the factor the learned error's spectrum is multiplied by
    each period (Srinivasan & Shaw's regeneration spectrum, MIMO)."""
    omega = learning_frequencies(loop.dt) if omega is None else np.asarray(omega, dtype=float)
    if loop._pole_at_one:
        omega = np.where(omega == 0.0, np.pi / loop.dt * 1e-7, omega)
    response = learning_filter_response(loop, learning_gain, omega) @ loop.error_response(omega)
    sigma = np.linalg.svd(np.eye(loop.n)[None] - response, compute_uv=False)[:, 0]
    return omega, np.abs(q_filter_response(q_cutoff_hz, loop.dt, omega)) * sigma


def learning_condition(loop, q_cutoff_hz, learning_gain):
    """max over ω of σ_max[Q(I − B·H)]: < 1 is the condition for the learning to converge."""
    return float(learning_spectrum(loop, q_cutoff_hz, learning_gain)[1].max())


def largest_converging(condition, value, smallest, resolution=1e-3):
    """The largest x in [smallest, value] with condition(x) < 1 (bisection, taken as
    monotone; rounded down to 2 significant digits, which leaves room for the arm's own loop
    when the condition was taken on a decoupled joint), None when not even `smallest` converges."""
    if condition(smallest) >= 1.0:
        return None
    low, high = smallest, value
    while high - low > resolution * high:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if condition(middle) < 1.0 else (low, middle)
    digits = 1 - int(np.floor(np.log10(low)))
    rounded = np.floor(low * 10**digits) / 10**digits
    return float(rounded if rounded > 0 else low)
