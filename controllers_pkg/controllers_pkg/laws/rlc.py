"""rlc: the PD of `pd` plus the repetitive learning memory (Fig. 5).

RLC memory on a switch: `start` (the law becoming active) empties the memory, so the
first period after a switch is plain PD and learning begins from the measured state.
A memory filled while another law closed the loop would hold the integral of an error
this law did not cause, and apply it all at once on the switch. A new target keeps the
memory: what was learned compensates the deck's disturbance, which changes little with
a small move, and is relearned within a few periods after a large one.
"""

from controllers_pkg.discrete_loop import DiscreteLoop, learning_condition
from controllers_pkg.laws.pd import PdLaw
from controllers_pkg.repetitive_learning import RepetitiveMemory, learning_refusal


class RepetitiveLearningLaw(PdLaw):
    """PD + w, w from the delay loop with T_d = `delay_period`."""

    name = "rlc"

    def __init__(self, arm, params):
        super().__init__(arm, params)
        self.delay = params["delay_period"]
        self.retention = 1.0
        self.learning_condition = None  # max σ_max[Q(I − B·H)] at the design point, < 1
        self.memory = RepetitiveMemory(
            self.joint_count,
            params["dt"],
            self._longest_delay(),
            params["q_filter_cutoff"],
            params["learning_gain"],
        )

    def _longest_delay(self):
        return self.params["delay_period"]

    def _target_changed(self, target):
        if super()._target_changed(target):
            design = self.linearisation
            # The learning condition on the arm's own discrete loop at this setpoint (MIMO).
            loop = DiscreteLoop(
                design.mass,
                design.stiffness,
                design.gains,
                self.params["dt"],
                self.params["command_delay_steps"],
            )
            cutoff, gain = self.params["q_filter_cutoff"], self.params["learning_gain"]
            condition = learning_condition(loop, cutoff, gain)
            problem = learning_refusal(loop, cutoff, gain, condition)
            if problem is not None:
                design.design_point = None  # redesign at the next target
                raise ValueError(f"{problem[0]}: {problem[1]}")
            self.learning_condition = condition
            # Kp + K_g = M·a: the closed loop's stiffness, what b(s) inverts along with M s² and Kd s.
            self.memory.set_learning_filter(
                design.mass, design.gains.damping, design.gains.stiffness + design.stiffness
            )

    def _reset(self, t, q, v):
        super()._reset(t, q, v)
        self.memory.reset(self.target - q)

    def _command(self, t, q, v, ship):
        torque, error = self._position_command(t, q, v)
        dt = self.params["dt"]
        steps = 1 if self._last_time is None else max(1, round((t - self._last_time) / dt))
        # Samples the loop skipped (a lost state in real-time mode) repeat the present error.
        delay, retention = self._learning(t, ship)
        for _ in range(steps):
            learned = self.memory.step(error, delay, retention)
        return [a + b for a, b in zip(torque, learned.tolist())]

    def _learning(self, t, ship):
        """(delay [s], retention of the memory) for this sample."""
        return self.delay, self.retention
