"""rlc and adaptive_rlc: the PD of `pd` plus the repetitive learning memory (Fig. 5).

RLC memory on a switch: `start` (the law becoming active) empties the memory, so the
first period after a switch is plain PD and learning begins from the measured state.
A memory filled while another law closed the loop would hold the integral of an error
this law did not cause, and apply it all at once on the switch. A new target keeps the
memory: what was learned compensates the deck's disturbance, which changes little with
a small move, and is relearned within a few periods after a large one.

adaptive_rlc (beyond the paper) measures the wave period on line from the deck's
vertical acceleration (wave_period) and lets the delay follow it with a time constant of
one period, read between samples (fractional delay), so learning follows a drifting
period. The period estimate keeps running while the law is inactive: it depends on the
sea only. Without a deck sample it keeps its last delay.
"""
from controllers_pkg.position_hold_law import PositionHoldLaw
from controllers_pkg.repetitive_learning import RepetitiveMemory
from controllers_pkg.wave_period import WavePeriodEstimator


class RepetitiveLearningLaw(PositionHoldLaw):
    """PD + w, w from the delay loop with T_d = `delay_period`."""

    name = "rlc"

    def __init__(self, arm, params):
        super().__init__(arm, params)
        self.delay = params["delay_period"]
        self.memory = RepetitiveMemory(self.joint_count, params["dt"], self._longest_delay(),
                                       params["q_filter_cutoff"], params["learning_gain"])

    def _longest_delay(self):
        return self.params["delay_period"]

    def _target_changed(self, target):
        if self.linearisation.design_for(target):
            design = self.linearisation
            # Kp + K_g = M·a: the closed loop's stiffness, what b(s) inverts along with M s² and Kd s.
            self.memory.set_learning_filter(design.mass, design.gains.damping, design.gains.stiffness + design.stiffness)

    def _reset(self, t, q, v):
        super()._reset(t, q, v)
        self.memory.reset(self.target - q)

    def _command(self, t, q, v, ship):
        torque, error = self._position_command(t, q, v)
        dt = self.params["dt"]
        steps = 1 if self._last_time is None else max(1, round((t - self._last_time) / dt))
        # Samples the loop skipped (a lost state in real-time mode) repeat the present error.
        for _ in range(steps):
            learned = self.memory.step(error, self._current_delay(t, ship, steps * dt))
        return torque + learned

    def _current_delay(self, t, ship, elapsed):
        return self.delay


class AdaptiveRepetitiveLearningLaw(RepetitiveLearningLaw):
    """RLC whose delay follows the on-line wave period estimate."""

    name = "adaptive_rlc"
    needs_ship = True

    def __init__(self, arm, params):
        super().__init__(arm, params)
        self.estimator = WavePeriodEstimator(params["delay_period"], params["period_min"], params["period_max"],
                                             params["period_adaptation"])
        self._estimated_at = None

    def _longest_delay(self):
        return self.params["period_max"]

    def _current_delay(self, t, ship, elapsed):
        if ship is not None and t != self._estimated_at:
            self._estimated_at = t
            period = self.estimator.update(t, float(ship.linear_acceleration[2]))
            self.delay += (period - self.delay) * min(1.0, elapsed / self.delay)
        return min(max(self.delay, self.memory.min_delay), self.memory.max_delay)
