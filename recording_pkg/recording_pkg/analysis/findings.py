"""The paper's reported results set against ours: one verdict per finding, from metrics alone.

The paper (Love, Jansen & Pin, "On the modeling of robots operating on ships", §IV, the
simulations of a 3-DOF arm with a 500 lb payload in sea state 5: H1/3 = 7 ft, period
6 s) reports three results on the tip error; each is checked here on the runs of
metrics.json (`runs`, each with its `label`), in the deck frame (the tip is held still
relative to the deck), in inches:

1. regular waves, PD alone (Figs. 6-7): "the vertical and horizontal tracking error
   exceed 1 inch" -> ratio = the smaller of the horizontal and vertical peak over 1 in;
   reproduced when > 1;
2. regular waves, RLC with T_d = the wave period (Figs. 6-7): "a reduction of the
   vertical and horizontal position error by over an order of magnitude" -> ratio =
   the smaller of PD's RMS over RLC's RMS (horizontal, vertical) once RLC has learnt,
   over 90-120 s (RLC repeats PD's error in its first period and learns over the next:
   the whole run's ratio is shown beside it), over the whole run when a run is
   shorter; reproduced when > 10;
3. irregular waves, fixed-delay RLC (Figs. 8-9): "the variations in the wave period
   negatively impact the performance of the fixed time delay RLC", with "some benefit"
   from 90 to 120 s -> ratio = the larger of PD's RMS over RLC's RMS; reproduced when
   below NO_CLEAR_GAIN (no gain near finding 2's order of magnitude); the 90-120 s
   ratio is shown beside it.

A run's role is its sea's motion model (metrics `sea.motion_model`: regular or
irregular) and its controller (the only one of its `controller_switches`); a finding
whose runs are missing says so instead of a verdict.
"""

from dataclasses import dataclass
from typing import List, Optional

PAPER = "Love, Jansen & Pin"
INCH_CLAIM = 1.0  # in: "exceed 1 inch"
ORDER_OF_MAGNITUDE = 10.0  # "by over an order of magnitude"
NO_CLEAR_GAIN = 2.0  # a reduction below 2x is no clear gain
FRAME = "deck"
DIRECTIONS = ("horizontal", "vertical")


@dataclass
class Finding:
    key: str
    title: str
    paper: str  # the paper's statement, quoted
    citation: str  # section and figure
    paper_figure: str  # the paper's number, as it states it
    ours: str  # our numbers, in words
    ratio: Optional[float]
    criterion: str
    reproduced: Optional[bool]  # None: the runs it needs are missing

    @property
    def verdict(self):
        if self.reproduced is None:
            return f"not checked: {self.ours}"
        word = "reproduced" if self.reproduced else "not reproduced"
        return f"{word} (ratio {ratio_text(self.ratio)}; {self.criterion})"


def ratio_text(value):
    """A ratio to three significant digits, without an exponent."""
    return f"{value:.0f}" if abs(value) >= 1000 else f"{value:.3g}"


def effective_switches(switches):
    """The switches that took effect: of several at one time (a run starting on its
    controller records the simulator's default first), the last."""
    kept = []
    for switch in switches:
        if kept and switch["time_s"] == kept[-1]["time_s"]:
            kept[-1] = switch
        elif not kept or switch["controller"] != kept[-1]["controller"]:
            kept.append(switch)
    return kept


def controller_of(run):
    """The run's only controller, or None for a run that switched (or names none)."""
    names = {s["controller"] for s in effective_switches(run.get("controller_switches", []))}
    return names.pop() if len(names) == 1 else None


def motion_model_of(run):
    return (run.get("sea") or {}).get("motion_model")


def find_run(runs, motion_model, controller):
    """The first run of `runs` on a sea of `motion_model` driven by `controller` alone;
    of several, the first with the computation delay the controllers are designed for
    (`command_delay_steps` other than 0: the paper's sampled controller)."""
    found = [
        run
        for run in runs
        if motion_model_of(run) == motion_model
        and controller_of(run) == controller
        and FRAME in run.get("tip_error", {})
    ]
    delayed = [run for run in found if run.get("command_delay_steps") != 0]
    return (delayed or found or [None])[0]


def error(run, direction, stat="rms", window=False):
    entry = run["tip_error"][FRAME]
    if window:
        entry = entry.get("window_90_120")
        if entry is None:
            return None
    return entry[direction][f"{stat}_in"]


def _late_ratios(pd, rlc):
    """{direction: PD's RMS over RLC's in the 90-120 s window}, or {} when a run lacks it."""
    late = {d: (error(pd, d, window=True), error(rlc, d, window=True)) for d in DIRECTIONS}
    if not all(a is not None and b for a, b in late.values()):
        return {}
    return {d: a / b for d, (a, b) in late.items()}


def _missing(key, title, paper, citation, paper_figure, criterion, what):
    return Finding(key, title, paper, citation, paper_figure, f"no {what} run", None, criterion, None)


def findings(runs) -> List[Finding]:
    """The three findings of the module doc over metrics.json's `runs`."""
    result = []
    regular_pd, regular_rlc = find_run(runs, "regular", "pd"), find_run(runs, "regular", "rlc")
    irregular_pd, irregular_rlc = find_run(runs, "irregular", "pd"), find_run(runs, "irregular", "rlc")

    title, citation = "PD alone exceeds 1 in (regular waves)", "§IV, Figs. 6-7"
    paper = "Under these sea states, the vertical and horizontal tracking error exceed 1 inch."
    criterion = f"peak / {INCH_CLAIM:g} in > 1"
    if regular_pd is None:
        result.append(
            _missing("pd_over_an_inch", title, paper, citation, "> 1 in", criterion, "regular-wave PD")
        )
    else:
        peaks = {d: error(regular_pd, d, "max") for d in DIRECTIONS}
        ratio = min(peaks.values()) / INCH_CLAIM
        ours = f"{regular_pd['label']}: peak horizontal {peaks['horizontal']:.3g} in, vertical {peaks['vertical']:.3g} in"
        result.append(
            Finding("pd_over_an_inch", title, paper, citation, "> 1 in", ours, ratio, criterion, ratio > 1.0)
        )

    title = "RLC cuts the error by over 10x (regular waves)"
    paper = (
        "The results in Figures 6 and 7 show a reduction of the vertical and horizontal position error "
        "by over an order of magnitude with the introduction of the RLC."
    )
    if regular_pd is None or regular_rlc is None:
        criterion = f"PD RMS / RLC RMS > {ORDER_OF_MAGNITUDE:g}"
        result.append(
            _missing(
                "rlc_order_of_magnitude",
                title,
                paper,
                citation,
                "> 10x",
                criterion,
                "regular-wave PD and RLC",
            )
        )
    else:
        ratios = {d: error(regular_pd, d) / error(regular_rlc, d) for d in DIRECTIONS}
        ours = (
            f"{regular_pd['label']} / {regular_rlc['label']} RMS over the run: horizontal "
            f"{ratio_text(ratios['horizontal'])}x, vertical {ratio_text(ratios['vertical'])}x"
        )
        late = _late_ratios(regular_pd, regular_rlc)
        if late:  # the learnt error: RLC repeats PD's first period and learns over the next ones
            ours += "; once learnt, 90-120 s: " + ", ".join(f"{d} {ratio_text(r)}x" for d, r in late.items())
            ratio, criterion = min(late.values()), f"PD RMS / RLC RMS over 90-120 s > {ORDER_OF_MAGNITUDE:g}"
        else:
            ratio, criterion = min(ratios.values()), f"PD RMS / RLC RMS > {ORDER_OF_MAGNITUDE:g}"
        result.append(
            Finding(
                "rlc_order_of_magnitude",
                title,
                paper,
                citation,
                "> 10x",
                ours,
                ratio,
                criterion,
                ratio > ORDER_OF_MAGNITUDE,
            )
        )

    title, citation = "Fixed-delay RLC gains nothing clear (irregular waves)", "§IV, Figs. 8-9"
    paper = (
        "Clearly, the variations in the wave period negatively impact the performance of the fixed time "
        "delay RLC. There are some time segments (from 90 to 120 seconds) where it appears there is some "
        "benefit to using RLC."
    )
    criterion = f"PD RMS / RLC RMS < {NO_CLEAR_GAIN:g}"
    if irregular_pd is None or irregular_rlc is None:
        result.append(
            _missing(
                "rlc_no_gain_irregular",
                title,
                paper,
                citation,
                "no clear gain",
                criterion,
                "irregular-wave PD and RLC",
            )
        )
    else:
        ratios = {d: error(irregular_pd, d) / error(irregular_rlc, d) for d in DIRECTIONS}
        ratio = max(ratios.values())
        ours = (
            f"{irregular_pd['label']} / {irregular_rlc['label']} RMS: horizontal {ratio_text(ratios['horizontal'])}x, "
            f"vertical {ratio_text(ratios['vertical'])}x"
        )
        late = _late_ratios(irregular_pd, irregular_rlc)
        if late:
            ours += "; 90-120 s: " + ", ".join(f"{d} {ratio_text(r)}x" for d, r in late.items())
        result.append(
            Finding(
                "rlc_no_gain_irregular",
                title,
                paper,
                citation,
                "no clear gain",
                ours,
                ratio,
                criterion,
                ratio < NO_CLEAR_GAIN,
            )
        )
    return result


# What the paper reports for each role, shown in the summary beside our numbers.
PAPER_BESIDE = {
    ("regular", "pd"): "> 1 in, horizontal and vertical (§IV, Figs. 6-7)",
    ("regular", "rlc"): "PD's error / 10 or less (§IV, Figs. 6-7)",
    ("irregular", "pd"): "baseline of Figs. 8-9 (§IV; no number given)",
    ("irregular", "rlc"): "no clear gain over PD; some from 90 to 120 s (§IV, Figs. 8-9)",
}


def paper_beside(run):
    """The paper's reported figure for this run's role, or 'beyond the paper'."""
    return PAPER_BESIDE.get((motion_model_of(run), controller_of(run)), "beyond the paper")
