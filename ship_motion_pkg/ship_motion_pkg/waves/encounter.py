"""Encounter frequency (paper Eq. 4), kept signed.

ω_e = ω − ω²·V·cos μ / g for a ship at speed V and relative wave heading μ (π: head
seas, 0: following seas). The paper prints |·|; the sign matters: in following seas a
short wave that the ship overtakes (ω_e < 0) is met from the bow, and cos(|ω_e| t + γ)
would reverse the phase relation between heave, pitch and roll for that component.
A component is written Re{H ζ exp(i(ω_e t + γ))} with the signed ω_e.
"""

import numpy as np


def encounter_frequency(omega, speed, relative_heading, gravity=9.80665):
    """Signed encounter frequency [rad/s] of waves of frequency `omega` [rad/s] (deep water)."""
    omega = np.asarray(omega, dtype=float)
    return omega - omega**2 * speed * np.cos(relative_heading) / gravity
