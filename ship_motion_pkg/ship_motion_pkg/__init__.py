"""Wave spectra, ship response (RAOs) and 6-DOF deck motion; the sea_state node.

Public API: `deck_motion(params, t) -> DeckMotion` (see docs/interfaces.md) and the
`DeckSample` one instant of it carries.
"""

from ship_motion_pkg.deck_motion import DeckMotion, DeckSample, deck_motion

__all__ = ["DeckMotion", "DeckSample", "deck_motion"]
