"""RAOs of a ship from its main dimensions (no hydrodynamic database needed).

The narrative (what it does and why) is in docs/ship_motion.md.
"""

import numpy as np
from shipsim_common.parameter_spec import ParameterError

from ship_motion_pkg.response.base import ShipResponse
from ship_motion_pkg.vessels import VESSELS

GRAVITY = 9.80665
WATER_DENSITY = 1025.0
# Panels on each half of the hull. The sections vary linearly between stations (which
# gets the waterplane area within 0.02 %); the wave factor is integrated exactly (__init__).
STATIONS = 48
# The response parameters that override the vessel preset's hull data (0 = the preset's).
_HULL_PARAMETERS = {
    "ship_length": "length",
    "ship_beam": "beam",
    "ship_draught": "draught",
    "block_coefficient": "block_coefficient",
    "metacentric_height": "metacentric_height",
}


def waterplane_coefficient_estimate(block_coefficient):
    """C_wp ≈ (1 + 2 C_b)/3 (Schneekluth & Bertram 1998)."""
    return (1.0 + 2.0 * block_coefficient) / 3.0


def slope_fit(q, span):
    """G(q, ℓ): e^{−iqs} over a span ℓ is best fitted by a rigid tilt −i·G (G → q for qℓ → 0)."""
    x = q * span / 2.0
    small = np.abs(x) < 1e-3
    xs = np.where(small, 1.0, x)
    exact = 3.0 * (np.sin(xs) - xs * np.cos(xs)) / xs**3 * q
    series = q * (1.0 - x**2 / 10.0)  # 3(sin x − x cos x)/x³ = 1 − x²/10 + O(x⁴)
    return np.where(small, series, exact)


def sinc_half(q, span):
    """sin(qℓ/2)/(qℓ/2), 1 at q = 0."""
    return np.sinc(q * span / (2.0 * np.pi))


class ParametricResponse(ShipResponse):
    """RAOs from L, B, T, C_b, GM, roll gyration and damping (see the module docstring)."""

    def __init__(
        self,
        length,
        beam,
        draught,
        block_coefficient,
        metacentric_height,
        roll_damping_ratio=0.1,
        roll_gyration_ratio=0.4,
        waterplane_coefficient=0.0,
        gravity=GRAVITY,
    ):
        self.length = float(length)
        self.beam = float(beam)
        self.block_coefficient = float(block_coefficient)
        self.waterplane_coefficient = float(waterplane_coefficient) or waterplane_coefficient_estimate(
            self.block_coefficient
        )
        if not self.block_coefficient <= self.waterplane_coefficient < 1.0:
            raise ValueError(
                f"waterplane coefficient {self.waterplane_coefficient:g} must lie in "
                f"[C_b, 1) = [{self.block_coefficient:g}, 1)"
            )
        self.section_draught = float(draught) * self.block_coefficient / self.waterplane_coefficient
        self.roll_damping_ratio = float(roll_damping_ratio)
        self.gravity = float(gravity)
        self.roll_natural_frequency = np.sqrt(gravity * metacentric_height) / (roll_gyration_ratio * beam)
        # Every integrand vanishes at the bow and stern (b = 0 there). Integrated as its
        # piecewise-linear interpolant on evenly spaced stations, times e^{−i k_x x}, the
        # integral is exact at any k_x: Σ f_j e^{−i k_x x_j} h sinc²(k_x h/2) (the Fourier
        # transform of the hat functions), so short waves along a long hull cannot alias.
        # The hull is fore-aft symmetric: only the stations x ≥ 0 are kept, with weight h
        # at x = 0 and 2h elsewhere, cos for the even and sin for the odd integrands.
        self.x = np.linspace(0.0, self.length / 2.0, STATIONS + 1)
        self.spacing = self.x[1]
        self.dx = np.full(self.x.shape, 2.0 * self.spacing)
        self.dx[0] = self.spacing
        exponent = self.waterplane_coefficient / (1.0 - self.waterplane_coefficient)
        self.breadth = self.beam * (1.0 - (2.0 * self.x / self.length) ** exponent)

    def transfer(self, omega, relative_heading, speed):
        omega = np.asarray(omega, dtype=float)
        mu = np.broadcast_to(np.asarray(relative_heading, dtype=float), omega.shape)
        g, te, rho = self.gravity, self.section_draught, WATER_DENSITY
        x, dx, b = self.x, self.dx, self.breadth
        k = omega**2 / g
        kx, ky = k * np.cos(mu), k * np.sin(mu)
        omega_e = omega - k * speed * np.cos(mu)
        col = lambda a: a[:, None]
        phase = col(kx) * x
        hat = col(np.sinc(kx * self.spacing / (2.0 * np.pi)) ** 2)
        even, odd = np.cos(phase) * hat, np.sin(phase) * hat
        across = sinc_half(col(ky), b)

        ke = col(omega_e**2 / g)
        amplitude_ratio = 2.0 * np.sin(ke * b / 2.0) * np.exp(-ke * te)
        # b33 ~ ρ g² (k_e b)²/|ω_e|³ → 0 as ω_e → 0, so that limit is taken exactly.
        abs_we = col(np.abs(omega_e))
        damping = np.where(
            abs_we > 0, rho * g**2 * amplitude_ratio**2 / np.where(abs_we > 0, abs_we, 1.0) ** 3, 0.0
        )
        restoring, mass = rho * g * b, rho * b * te
        kappa = np.exp(-np.abs(col(kx)) * te) * across
        force_real = kappa * (restoring - col(omega**2) * mass)
        force_imag = kappa * col(np.sign(omega_e) * omega) * damping
        dynamic = (restoring - col(omega_e**2) * 2.0 * mass) + 1j * col(omega_e) * damping
        heave = ((force_real * even) @ dx + 1j * ((force_imag * even) @ dx)) / (dynamic @ dx)
        # pitch = −∫x F / ∫x² D, and ∫ x P e^{−i k_x x} = −2i ∫₀ x P sin(k_x x).
        pitch = (
            1j
            * ((force_real * odd) @ (x * dx) + 1j * ((force_imag * odd) @ (x * dx)))
            / (dynamic @ (x * x * dx))
        )

        inertia = b**3 * dx
        slope = (slope_fit(col(ky), b) * even) @ inertia / inertia.sum()
        r = omega_e / self.roll_natural_frequency
        roll = -1j * slope / (1.0 - r**2 + 2j * self.roll_damping_ratio * r)

        kt = k * te
        depth_mean = np.where(kt > 1e-9, -np.expm1(-kt) / np.where(kt > 1e-9, kt, 1.0), 1.0)
        field = depth_mean * ((across * even) @ (b * dx)) / (b @ dx)
        tilt = depth_mean * ((across * odd) @ (x * b * dx)) / ((x * x * b) @ dx)  # times −i
        surge = -1j * np.cos(mu) * field
        sway = -1j * np.sin(mu) * field
        yaw = -np.sin(mu) * tilt
        return np.stack([surge, sway, heave, roll, pitch, yaw], axis=-1).astype(complex)


def parametric_response(params):
    """The ParametricResponse of resolved response parameters: the vessel preset, with
    every hull dimension given as > 0 overriding the preset's."""
    vessel = params["vessel"]
    preset = VESSELS.get(vessel)
    hull = {}
    for parameter, field in _HULL_PARAMETERS.items():
        value = params[parameter]
        if value == 0.0:
            if preset is None:
                raise ParameterError(parameter, "must be > 0 when vessel is 'custom'")
            value = getattr(preset, field)
        hull[field] = value
    try:
        return ParametricResponse(
            **hull,
            roll_damping_ratio=params["roll_damping_ratio"],
            roll_gyration_ratio=params["roll_gyration_ratio"],
            waterplane_coefficient=params["waterplane_coefficient"],
        )
    except ValueError as error:
        raise ParameterError("waterplane_coefficient", str(error)) from None
