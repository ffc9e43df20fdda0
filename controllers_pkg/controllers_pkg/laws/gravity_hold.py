"""gravity_hold: the safe fallback as a law of its own (gravity compensation plus damping)."""

from controllers_pkg.laws.base import ControlLaw


class GravityHoldLaw(ControlLaw):
    """τ = G(q) − M(q)·c·v (safe_hold); ignores the target, has no state."""

    name = "gravity_hold"
    needs_ship = True  # gravity in the deck's attitude

    def _reset(self, t, q, v):
        pass

    def _command(self, t, q, v, ship):
        return self.safe_command(q, v, ship)
