"""The point the tip is meant to hold during a run: the reference of the tip error.

The reference is a list of pieces in time order, each a point fixed in `deck` or
`world` from its start time on; a tip sample is compared with the newest piece that
started at or before its stamp (samples before the first piece are left out):

- each /arm/setpoint message (PointStamped), from its stamp: every controller takes it;
- before the first /arm/setpoint (or without any), the start setpoint of the controller
  active at the time, from its parameters `setpoint_frame` and `setpoint` in the run's
  metadata (run_metadata.scenario_sections; run_inprocess stores the scenario, a node
  graph's recorder the --params-file it was given). The active controller comes from
  /arm/active_controller_state (the first one from the start of the run), else the
  simulator's `active_controller` parameter.
  - `deck` / `world`: that point, fixed in that frame;
  - `none` (the default): the tip in deck when the controller was activated, as the
    law then holds the joint positions measured at activation (controllers_pkg
    control_law: `start`);
  - `joint`: joint positions, fixed in deck as the tip point of the URDF recorded on
    /robot_description (its forward kinematics, urdf_kinematics; recording_pkg may
    not use arm_dynamics_pkg's Arm, docs/design.md: recording knows message types
    only). The tip is the URDF link whose origin, at the first recorded joint state,
    is the recorded deck-frame tip of that stamp (the arm is mounted at the deck
    origin: the deck frame is the mount). Without the URDF, the joint states or such a
    link, the first recorded tip position, held in deck, stands in and the piece's
    source says why;
- when the metadata names no controller (no scenario in it): the first recorded tip
  position, held in deck (the paper's "commanded to stay at a specific position", §V).
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np

from recording_pkg.run_file.run_metadata import RECORD_NAME, node_section, scenario_sections
from recording_pkg.run_file.urdf_kinematics import UrdfError, UrdfKinematics

FRAMES = ("deck", "world")
# Defaults of the nodes' parameters, for a run whose metadata leaves them out
# (controllers_pkg.controller_parameters NODE_PARAMETERS, arm_dynamics_pkg.simulator_parameters
# SIMULATION_PARAMETERS;
# recording_pkg knows message types only, so they are restated here).
SETPOINT_FRAME_DEFAULT = "none"
SETPOINT_DEFAULT = (0.0, 0.0, 0.0)
ACTIVE_CONTROLLER_DEFAULT = "pd"
FIRST_TIP = "first tip position in deck"
# The recorded tip and this forward kinematics are the same float64 chain of transforms
# (agreeing to ~1e-15 m); a link next to the tip is centimetres or more away.
TIP_LINK_TOLERANCE = 1e-6  # m


@dataclass(frozen=True)
class ReferencePiece:
    start_s: float  # sim time from which it holds (-inf: from the start)
    frame: Optional[str]  # "deck" or "world"; None: not known (its samples are left out)
    point: Optional[np.ndarray]  # (3,) m in `frame`
    source: str  # where it comes from, for the report

    def as_dict(self):
        return {
            "start_s": None if np.isinf(self.start_s) else self.start_s,
            "frame": self.frame,
            "point_m": None if self.point is None else [float(x) for x in self.point],
            "source": self.source,
        }


def _point_text(point):
    # 0.1 mm, far below the errors of interest; + 0.0 turns a rounded -0.0 into 0.0.
    return "[" + ", ".join(f"{round(float(x), 4) + 0.0:.4f}" for x in point) + "] m"


def _tip_at(tip_deck, t):
    """The deck-frame tip of the newest sample at or before `t` (the first for an earlier t)."""
    index = max(int(np.searchsorted(tip_deck.t, t, side="right")) - 1, 0)
    return np.asarray(tip_deck.values[index], dtype=float)


def _first_tip(start, tip_deck, why):
    if tip_deck is None:
        return ReferencePiece(start, None, None, f"{FIRST_TIP} needed ({why}), but no tip position in deck")
    return ReferencePiece(start, "deck", _tip_at(tip_deck, -np.inf), f"{FIRST_TIP} ({why})")


def controller_piece(start, controller, parameters, tip_deck, joint_tip):
    """The piece of `controller` activated at `start` with node `parameters`; `joint_tip`
    maps joint positions to (tip point in deck, link name) or (None, why not)."""
    frame = str(parameters.get("setpoint_frame", SETPOINT_FRAME_DEFAULT))
    numbers = parameters.get("setpoint", list(SETPOINT_DEFAULT))
    if frame in FRAMES:
        try:
            point = np.array(numbers, dtype=float)
        except (TypeError, ValueError):
            point = np.zeros(0)
        if point.shape != (3,) or not np.all(np.isfinite(point)):
            return ReferencePiece(
                start, None, None, f"{controller}: {frame} setpoint {numbers!r} is not a point"
            )
        return ReferencePiece(
            start, frame, point, f"{controller}: {frame} setpoint {_point_text(point)} (run metadata)"
        )
    if frame == "joint":
        point, why = joint_tip(numbers)
        if point is None:
            return _first_tip(start, tip_deck, f"a stand-in: {controller} holds a joint setpoint, and {why}")
        return ReferencePiece(
            start,
            "deck",
            point,
            f"{controller}: joint setpoint {numbers!r} rad, tip "
            f"{_point_text(point)} in deck by the recorded URDF ({why})",
        )
    if frame == SETPOINT_FRAME_DEFAULT:
        if tip_deck is None:
            return ReferencePiece(
                start,
                None,
                None,
                f"{controller}: holds its position at activation, but no tip position in deck is known",
            )
        point = _tip_at(tip_deck, start)
        return ReferencePiece(
            start,
            "deck",
            point,
            f"{controller}: holds its position at activation, "
            f"{_point_text(point)} in deck (setpoint_frame none)",
        )
    return ReferencePiece(start, None, None, f"{controller}: unknown setpoint_frame {frame!r}")


class JointTip:
    """Joint positions -> deck-frame tip point by the forward kinematics of the run's
    recorded URDF (see the module doc for how the tip link is found); built on first use."""

    def __init__(self, run, tip_deck):
        self.run, self.tip_deck = run, tip_deck
        self.found = None  # (kinematics, joint names, link) or a phrase: why there is none

    def __call__(self, numbers):
        if self.found is None:
            self.found = self._tip_link()
        if isinstance(self.found, str):
            return None, self.found
        kinematics, names, link = self.found
        try:
            q = np.array(numbers, dtype=float)
        except (TypeError, ValueError):
            q = np.zeros(0)
        if q.shape != (len(names),) or not np.all(np.isfinite(q)):
            return None, f"{numbers!r} are not {len(names)} joint positions ({', '.join(names)})"
        return kinematics.link_origins(names, q)[link], f"link {link}"

    def _tip_link(self):
        run, tip = self.run, self.tip_deck
        if run.robot_description is None:
            return "no /robot_description recorded for its forward kinematics"
        if run.joint_position is None or tip is None:
            return "no joint states and deck-frame tip recorded to find the tip link by"
        both, state, sample = np.intersect1d(run.joint_position.t, tip.t, return_indices=True)
        if not len(both):
            return "no joint state shares a stamp with a tip position, to find the tip link by"
        try:
            kinematics = UrdfKinematics(run.robot_description)
        except UrdfError as error:
            return str(error)
        names = list(run.joint_position.names)
        origins = kinematics.link_origins(names, run.joint_position.values[state[0]])
        distance, link = min(
            (float(np.linalg.norm(origin - tip.values[sample[0]])), link) for link, origin in origins.items()
        )
        if distance > TIP_LINK_TOLERANCE:
            return f"no link of /robot_description is at the recorded tip (the nearest, {link}, is {distance:.3g} m off)"
        return kinematics, names, link


def _activations(run, sections):
    """[(start s, controller)] at each change of the active controller, the first from -inf."""
    if run.active_controller is not None:
        changes = [
            (float(t), str(name).strip())
            for t, name in zip(run.active_controller.t, run.active_controller.values)
        ]
    else:
        name = node_section(sections, "simulator").get("active_controller", ACTIVE_CONTROLLER_DEFAULT)
        changes = [(-np.inf, str(name).strip())] if sections else []
    result = []
    for start, name in changes:
        if result and start == result[-1][0]:
            result.pop()  # switched again at the same instant: the later one holds
        if not result or name != result[-1][1]:
            result.append((start, name))
    return [(-np.inf, name) if k == 0 else (start, name) for k, (start, name) in enumerate(result)]


def reference_pieces(run, tip_deck):
    """[ReferencePiece] of the RunSeries `run` in time order, never empty; `tip_deck` the
    deck-frame tip Series (recorded or derived), None when not known."""
    sections = scenario_sections(run.metadata.get(RECORD_NAME, {}))
    first_message = run.setpoint.t[0] if run.setpoint is not None else np.inf
    pieces = []
    joint_tip = JointTip(run, tip_deck)
    for start, controller in _activations(run, sections) if sections else ():
        if start >= first_message:
            break
        pieces.append(
            controller_piece(start, controller, node_section(sections, controller), tip_deck, joint_tip)
        )
    if not pieces and run.setpoint is None:
        why = "a stand-in: no /arm/setpoint recorded and no controller setpoint in the run's metadata"
        pieces.append(_first_tip(-np.inf, tip_deck, why))
    if run.setpoint is not None:
        for t, point, frame in zip(run.setpoint.t, run.setpoint.values, run.setpoint.names):
            known = frame in FRAMES
            pieces.append(
                ReferencePiece(
                    float(t),
                    frame if known else None,
                    np.asarray(point, dtype=float),
                    "/arm/setpoint" if known else f"/arm/setpoint in unknown frame {frame!r}",
                )
            )
    return pieces


def reference_note(pieces):
    """One line: the sources of `pieces`, with their start times when there are several."""
    sources = []
    for piece in pieces:
        if not sources or sources[-1][1] != piece.source:
            sources.append((piece.start_s, piece.source))
    if len(sources) == 1:
        return sources[0][1]
    return "; ".join(
        source if np.isinf(start) else f"from {start:.3f} s: {source}" for start, source in sources
    )
