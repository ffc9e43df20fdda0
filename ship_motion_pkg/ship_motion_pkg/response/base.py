"""The ship response contract: complex RAOs per DOF, whatever their source.

Contract of `ShipResponse.transfer(omega, relative_heading, speed) -> (n, 6) complex`:

- `omega`: wave (absolute, earth-fixed) frequency [rad/s], shape (n,).
- `relative_heading` μ [rad], scalar or (n,): the angle from the ship's x axis (bow) to
  the direction the waves *travel*, counter-clockwise seen from above (towards port).
  μ = 180° head seas, μ = 0 following seas, μ = 90° beam seas coming from starboard
  (travelling towards port), μ = 270° beam seas from port.
- `speed` V [m/s] forward; the encounter frequency is ω_e = ω − ω² V cos μ / g
  (paper Eq. 4, signed).
- Result columns `[surge, sway, heave, roll, pitch, yaw]` in the contract axes (x bow,
  y port, z up), m/m and rad/m per unit wave amplitude, at the ship reference point.
  Rotations by the right-hand rule: roll > 0 lifts port (starboard down), pitch > 0
  puts the bow down, yaw > 0 turns the bow to port.
- Phase: with the wave elevation at the reference point ζ(t) = Re{ζ_a e^{i(ω_e t + γ)}},
  motion_j(t) = Re{H_j ζ_a e^{i(ω_e t + γ)}}. So in long waves heave → 1 (in phase with
  the elevation) and, in head seas, pitch → −i·k (bow down a quarter period after a crest).
"""

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")


class ShipResponse:
    """Base of every RAO source; see the module docstring for the contract."""

    def transfer(self, omega, relative_heading, speed):
        """Complex RAOs, shape (len(omega), 6), DOF order `DOF_NAMES`."""
        raise NotImplementedError
