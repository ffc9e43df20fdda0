"""Metrics of one run (metrics.json): tip error, torques, ship motion, switches, watchdog.

Tip error is the tip position minus the reference, in `deck` and in `world`:
- the reference (tip_reference) is /arm/setpoint (geometry_msgs/PointStamped, held from
  each message to the next; frame_id `deck` holds it relative to the deck, `world` in
  space), before it the start setpoint of the active controller from the run's
  metadata, and when nothing is known the first recorded tip position, held fixed
  relative to the deck; metrics.json and the report say which (`setpoint`, `reference`);
- the tip in a frame is /arm/tip_pose (deck) or /arm/tip_pose_world, or when one is not
  recorded, the other carried over with the deck pose (`tip_source`); a frame without
  an error says why (`left_out`);
- a point in the other frame is carried over with the deck pose from /ship/odom at
  the tip's stamp (position interpolated linearly, orientation by normalised linear
  interpolation of the quaternions, which at the ship-motion sample rates is far below
  the errors of interest);
- horizontal error = |(e_x, e_y)|, vertical = e_z; RMS and maximum of their magnitudes,
  in metres and inches (the paper reports inches, Figs. 6-9).
- the same over the paper's 90-120 s window (§IV on Figs. 8-9: "some benefit to using
  RLC" there), when the run covers it (`window_90_120`).
Torque: RMS and peak |τ| per joint of the applied effort (/joint_states) and of each
controller's command; with the URDF on /robot_description, each joint's effort limit,
the peak's share of it and the samples at the limit (`saturated_samples`, applied) or
beyond it (`beyond_limit_samples`, commands: what the simulator clips); `effort_rms_Nm`
is the RMS of |τ| over the joints (one number per run for effort ratios). Ship motion:
surge, sway, heave (deck origin in world) and roll, pitch, yaw (R = Rz(yaw)·Ry(pitch)·
Rx(roll), the paper's Eq. 7 order) with mean, standard deviation, extremes, significant
double amplitude 4σ (the narrow-band estimate of H1/3, cf. the paper's Table 1) and the
period at the spectral peak, in SI (m, rad), and under `display` in m and deg:
significant amplitude 2σ, RMS about the mean (σ) and peak |x − mean|. The deck's
linear acceleration at the mount (/ship/accel, turned into world with /ship/odom):
vertical, horizontal and total, RMS and peak in m/s² and g. The wave elevation
(/ship/wave_elevation): significant height 4σ, RMS and peak in m and ft. `sea`: the
sea_state parameters of the run's metadata that shape the motion (not the IMU's or
the publishing's), its motion model and a key shared by runs on one sea.
"""

import hashlib
import json
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field

import numpy as np
from shipsim_common.rotations import quaternion_matrices

from recording_pkg.analysis.run_series import Series
from recording_pkg.analysis.tip_reference import FRAMES, reference_note, reference_pieces
from recording_pkg.run_file.run_metadata import RECORD_NAME, SHARED_SECTION, scenario_sections

METRES_PER_INCH = 0.0254
METRES_PER_FOOT = 0.3048
STANDARD_GRAVITY = 9.80665  # m/s² per g
PAPER_WINDOW_S = (90.0, 120.0)  # §IV on Figs. 8-9: RLC seems to help from 90 to 120 s
# sea_state parameters that do not change the sea or the ship's motion: the IMU's and the publishing's.
NOT_SEA = ("publish_rate", "lookahead", "dt", "use_sim_time")
SHIP_DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
DIAGNOSTIC_LEVELS = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}
_STILL = 1e-12  # m or rad: a degree of freedom that does not move has no spectral peak


def normalised_quaternion_matrices(quaternions):
    """(n, 3, 3) rotation matrices of (n, 4) quaternions x, y, z, w, normalised first
    (recorded float32 round trips and interpolated ones are off the unit sphere)."""
    return quaternion_matrices(quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True))


def roll_pitch_yaw(quaternions):
    """(n, 3) roll, pitch, yaw of R = Rz(yaw)·Ry(pitch)·Rx(roll) (paper Eq. 7 order)."""
    r = normalised_quaternion_matrices(quaternions)
    roll = np.arctan2(r[:, 2, 1], r[:, 2, 2])
    pitch = -np.arcsin(np.clip(r[:, 2, 0], -1.0, 1.0))
    yaw = np.arctan2(r[:, 1, 0], r[:, 0, 0])
    return np.column_stack([roll, pitch, yaw])


def deck_pose_at(t, deck_position, deck_orientation):
    """Deck origin (n, 3) and rotation (n, 3, 3) in world at times `t` (s)."""
    origin = np.column_stack([np.interp(t, deck_position.t, deck_position.values[:, k]) for k in range(3)])
    q = np.asarray(deck_orientation.values, dtype=float).copy()
    # q and -q are one rotation: make neighbours agree before interpolating.
    flips = np.cumsum(np.concatenate([[0], (np.sum(q[1:] * q[:-1], axis=1) < 0).astype(int)])) % 2
    q[flips == 1] *= -1
    qt = np.column_stack([np.interp(t, deck_orientation.t, q[:, k]) for k in range(4)])
    return origin, normalised_quaternion_matrices(qt)


@dataclass
class TipErrors:
    """The tip error of a run (see the module doc) and what it was measured with."""

    errors: dict  # frame -> (t (n,), e (n, 3)) for "deck" and "world"
    pieces: list  # tip_reference.ReferencePiece in time order
    tips: dict  # frame -> where its tip positions come from
    left_out: dict = field(default_factory=dict)  # frame -> why it (or some of its samples) has no error


def frame_tips(run):
    """({frame: Series of the tip in that frame}, {frame: source}): recorded, or derived
    from the other frame's tip and the deck pose (/ship/odom) at its stamps."""
    tips, sources = {}, {}
    recorded = {"deck": (run.tip_deck, "/arm/tip_pose"), "world": (run.tip_world, "/arm/tip_pose_world")}
    for frame, (series, topic) in recorded.items():
        if series is not None:
            tips[frame], sources[frame] = series, topic
    if run.deck_position is not None and run.deck_orientation is not None:
        for frame, other in (("deck", "world"), ("world", "deck")):
            if frame in tips or other not in tips:
                continue
            t, values = tips[other].t, np.asarray(tips[other].values, dtype=float)
            origin, rotation = deck_pose_at(t, run.deck_position, run.deck_orientation)
            derived = (
                np.einsum("nji,nj->ni", rotation, values - origin)
                if frame == "deck"
                else origin + np.einsum("nij,nj->ni", rotation, values)
            )
            tips[frame], sources[frame] = Series(t, derived), f"{sources[other]} and /ship/odom"
    return tips, sources


def _why_no_tip(run, frame):
    topic = "/arm/tip_pose" if frame == "deck" else "/arm/tip_pose_world"
    other = "/arm/tip_pose_world" if frame == "deck" else "/arm/tip_pose"
    if run.tip_deck is None and run.tip_world is None:
        return "no /arm/tip_pose or /arm/tip_pose_world recorded"
    return f"no {topic} recorded, and {other} cannot be carried over without /ship/odom"


def tip_error_analysis(run):
    """TipErrors of the RunSeries `run`: each frame's tip minus the reference piece in force."""
    tips, sources = frame_tips(run)
    pieces = reference_pieces(run, tips.get("deck")) if tips else []
    have_deck_pose = run.deck_position is not None and run.deck_orientation is not None
    result = TipErrors({}, pieces, sources)
    starts = np.array([piece.start_s for piece in pieces])
    frames = np.array([piece.frame or "" for piece in pieces])
    points = np.array([np.full(3, np.nan) if piece.point is None else piece.point for piece in pieces])
    for frame in FRAMES:
        tip = tips.get(frame)
        if tip is None:
            result.left_out[frame] = _why_no_tip(run, frame)
            continue
        index = np.searchsorted(starts, tip.t, side="right") - 1
        valid = index >= 0
        index = np.maximum(index, 0)
        target, held_in = points[index], frames[index]
        unknown = valid & (held_in == "")
        if unknown.any():
            result.left_out[frame] = pieces[index[np.argmax(unknown)]].source
        other = valid & (held_in != "") & (held_in != frame)
        if other.any() and not have_deck_pose:
            piece = pieces[index[np.argmax(other)]]
            result.left_out[frame] = (
                f"{piece.source} is in {piece.frame}: without /ship/odom it cannot be seen in {frame}"
            )
        elif other.any():
            origin, rotation = deck_pose_at(tip.t[other], run.deck_position, run.deck_orientation)
            if frame == "world":  # deck-held targets seen in world
                target[other] = origin + np.einsum("nij,nj->ni", rotation, target[other])
            else:  # world-held targets seen from the deck
                target[other] = np.einsum("nji,nj->ni", rotation, target[other] - origin)
            other[:] = False  # carried over: compared like the rest
        valid &= ~unknown & ~other
        if valid.any():
            result.errors[frame] = (tip.t[valid], (np.asarray(tip.values, dtype=float) - target)[valid])
        else:
            result.left_out.setdefault(frame, "no tip sample after the first setpoint")
    return result


def _note(analysis):
    return reference_note(analysis.pieces) if analysis.pieces else "none: no tip position recorded"


def tip_errors(run):
    """{'deck': (t, e (n, 3)), 'world': (t, e)} and a one-line note on the reference used."""
    analysis = tip_error_analysis(run)
    return analysis.errors, _note(analysis)


def _magnitude_stats(values):
    magnitude = np.abs(values)
    rms = float(np.sqrt(np.mean(magnitude**2)))
    peak = float(np.max(magnitude))
    return {"rms_m": rms, "max_m": peak, "rms_in": rms / METRES_PER_INCH, "max_in": peak / METRES_PER_INCH}


REFERENCE_PIECES_LISTED = 20  # metrics.json lists this many pieces (a streamed setpoint has thousands)


def tip_error_metrics(run):
    analysis = tip_error_analysis(run)
    pieces = analysis.pieces
    result = {
        "setpoint": _note(analysis),
        "reference": [piece.as_dict() for piece in pieces[:REFERENCE_PIECES_LISTED]],
        "reference_pieces": len(pieces),
        "tip_source": analysis.tips,
    }
    for frame, (t, e) in analysis.errors.items():
        result[frame] = {
            "horizontal": _magnitude_stats(np.hypot(e[:, 0], e[:, 1])),
            "vertical": _magnitude_stats(e[:, 2]),
            "samples": int(len(t)),
        }
        start, end = PAPER_WINDOW_S
        inside = (t >= start) & (t <= end)
        if len(t) and t[0] <= start and t[-1] >= end - 1e-6 and inside.any():
            w = e[inside]
            result[frame]["window_90_120"] = {
                "horizontal": _magnitude_stats(np.hypot(w[:, 0], w[:, 1])),
                "vertical": _magnitude_stats(w[:, 2]),
            }
    if analysis.left_out:
        result["left_out"] = analysis.left_out
    return result


def effort_limits(urdf):
    """{joint: effort limit [N·m]} of the URDF text's joints that declare one ({} without a URDF)."""
    if not urdf:
        return {}
    try:
        root = ElementTree.fromstring(urdf)
    except ElementTree.ParseError:
        return {}
    limits = {}
    for joint in root.iter("joint"):
        limit = joint.find("limit")
        if limit is not None and limit.get("effort") is not None:
            try:
                value = float(limit.get("effort"))
            except ValueError:
                continue
            if value > 0:
                limits[joint.get("name")] = value
    return limits


SATURATION_TOLERANCE = 1e-9  # relative: |τ| this close to the limit is at it (the simulator clips to it)


def torque_metrics(series, limits=None, applied=True):
    """Per joint RMS and peak |τ|; with `limits`, the limit, the peak's share of it and the
    samples at it (applied effort) or beyond it (a controller's command)."""
    values = np.asarray(series.values, dtype=float)
    if values.ndim != 2 or values.shape[1] == 0:
        return {}
    rms = np.sqrt(np.mean(values**2, axis=0))
    peak = np.max(np.abs(values), axis=0)
    names = (
        series.names
        if series.names and len(series.names) == values.shape[1]
        else [f"joint{i}" for i in range(values.shape[1])]
    )
    result = {}
    for k, (name, r, p) in enumerate(zip(names, rms, peak)):
        entry = {"rms_Nm": float(r), "peak_Nm": float(p)}
        limit = (limits or {}).get(name)
        if limit is not None:
            magnitude = np.abs(values[:, k])
            entry["limit_Nm"] = limit
            entry["peak_share_of_limit"] = float(p / limit)
            if applied:
                entry["saturated_samples"] = int(
                    np.count_nonzero(magnitude >= limit * (1 - SATURATION_TOLERANCE))
                )
            else:
                entry["beyond_limit_samples"] = int(
                    np.count_nonzero(magnitude > limit * (1 + SATURATION_TOLERANCE))
                )
        result[name] = entry
    return result


def effort_rms(series):
    """RMS over time of |τ| (the Euclidean norm over the joints) [N·m], or None."""
    values = np.asarray(series.values, dtype=float) if series is not None else np.empty((0, 0))
    if values.ndim != 2 or values.size == 0:
        return None
    return float(np.sqrt(np.mean(np.sum(values**2, axis=1))))


def ship_motion(run):
    """(t, (n, 6) surge, sway, heave, roll, pitch, yaw) from /ship/odom, or None."""
    if run.deck_position is None or run.deck_orientation is None:
        return None
    angles = roll_pitch_yaw(np.asarray(run.deck_orientation.values, dtype=float))
    return run.deck_position.t, np.column_stack([run.deck_position.values, np.unwrap(angles, axis=0)])


SPECTRUM_SEGMENT_S = 60.0  # Welch segment: resolves 2π/60 rad/s, ample for wave periods of 3-20 s


def welch_psd(samples, dt, segment):
    """One-sided power spectral density (per Hz) by Welch's method: Hann-windowed segments
    of `segment` samples overlapping by half, each detrended by its mean, periodograms
    averaged (the estimator scipy.signal.welch computes by default; written out here
    because importing scipy.signal costs a seventh of the analysis time budget)."""
    step = segment - segment // 2
    count = 1 + (len(samples) - segment) // step
    window = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(segment) / segment)  # periodic Hann
    frames = np.lib.stride_tricks.sliding_window_view(samples, segment)[::step][:count]
    frames = (frames - frames.mean(axis=1, keepdims=True)) * window
    power = np.mean(np.abs(np.fft.rfft(frames, axis=1)) ** 2, axis=0) * dt / np.sum(window**2)
    power[1 : -1 if segment % 2 == 0 else None] *= 2  # fold the negative frequencies
    return np.fft.rfftfreq(segment, dt), power


def motion_spectrum(t, x):
    """One-sided PSD per rad/s of x(t) against ω (rad/s): Welch, Hann segments of a quarter
    of the record or SPECTRUM_SEGMENT_S, whichever is longer (the whole record at most)."""
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1], dt)
    samples = np.interp(grid, t, x)
    segment = min(len(grid), max(16, len(grid) // 4, int(SPECTRUM_SEGMENT_S / dt)))
    f, psd = welch_psd(samples - samples.mean(), dt, segment)
    # S(ω) dω = S(f) df with ω = 2πf.
    return 2 * np.pi * f, psd / (2 * np.pi)


NORMAL_975 = 1.959963984540054  # the standard normal's 97.5 % quantile


def chi2_quantile(nu, z):
    """Wilson–Hilferty approximation of the χ²_ν quantile at the normal quantile z: at
    z = +1.96 within 0.3 % of the exact one for ν ≥ 3; at z = −1.96 within 1 % for ν ≥ 9
    (Fig. 1's 120 s records in 40 s segments give ν ≈ 9.6), 4 % at ν = 5, 16 % at ν = 3."""
    c = 2.0 / (9.0 * nu)
    return nu * (1.0 - c + z * np.sqrt(c)) ** 3


def welch_degrees_of_freedom(count, segment):
    """Equivalent degrees of freedom of a Welch average of `count` Hann segments of
    `segment` samples overlapping by half: 2K over 1 + 2 Σ (1 − j/K) ρ_j, ρ_j the squared
    overlap correlation of the windows j steps apart (Welch 1967)."""
    window = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(segment) / segment)
    step = segment - segment // 2
    total = np.sum(window**2)
    correction = 0.0
    for j in range(1, count):
        shift = j * step
        if shift >= segment:
            break
        rho = (np.sum(window[shift:] * window[: segment - shift]) / total) ** 2
        correction += 2 * (1 - j / count) * rho
    return 2 * count / (1 + correction)


def spectrum_with_band(t, x, segment_s):
    """(ω [rad/s], S(ω) per rad/s, low, high, ν): Welch with Hann segments of `segment_s`
    (the whole record at most) and its 95 % confidence band ν·S/χ²_ν(0.975) ..
    ν·S/χ²_ν(0.025)."""
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1], dt)
    samples = np.interp(grid, t, x)
    segment = max(16, min(len(grid), int(round(segment_s / dt))))
    step = segment - segment // 2
    count = 1 + (len(grid) - segment) // step
    f, psd = welch_psd(samples - samples.mean(), dt, segment)
    nu = welch_degrees_of_freedom(count, segment)
    omega, density = 2 * np.pi * f, psd / (2 * np.pi)
    return (
        omega,
        density,
        nu * density / chi2_quantile(nu, NORMAL_975),
        nu * density / chi2_quantile(nu, -NORMAL_975),
        nu,
    )


def ship_motion_metrics(run):
    motion = ship_motion(run)
    if motion is None or len(motion[0]) < 4:
        return {}
    t, dofs = motion
    result = {}
    for k, dof in enumerate(SHIP_DOFS):
        x = dofs[:, k]
        omega, psd = motion_spectrum(t, x)
        peak = int(np.argmax(psd[1:]) + 1) if len(psd) > 1 else 0
        unit = "m" if k < 3 else "rad"
        std = float(np.std(x))
        if std <= _STILL:
            peak = 0
        scale, shown = (1.0, "m") if k < 3 else (180.0 / np.pi, "deg")
        result[dof] = {
            "unit": unit,
            "mean": float(np.mean(x)),
            "std": std,
            "min": float(np.min(x)),
            "max": float(np.max(x)),
            "significant_double_amplitude": 4 * std,
            "peak_period_s": float(2 * np.pi / omega[peak]) if peak and omega[peak] > 0 else None,
            "display": {
                "unit": shown,
                "significant_amplitude": 2 * std * scale,
                "rms": std * scale,
                "peak": float(np.max(np.abs(x - np.mean(x)))) * scale,
            },
        }
    return result


def _acceleration_stats(values):
    magnitude = np.abs(values)
    rms, peak = float(np.sqrt(np.mean(magnitude**2))), float(np.max(magnitude))
    return {
        "rms_mps2": rms,
        "peak_mps2": peak,
        "rms_g": rms / STANDARD_GRAVITY,
        "peak_g": peak / STANDARD_GRAVITY,
    }


def deck_acceleration_world(run):
    """(t, (n, 3) linear acceleration of the deck origin in world [m/s²]) or None: /ship/accel
    (deck axes) turned with the deck orientation of /ship/odom at its stamps."""
    if run.deck_acceleration is None or run.deck_orientation is None or run.deck_position is None:
        return None
    t = run.deck_acceleration.t
    _, rotation = deck_pose_at(t, run.deck_position, run.deck_orientation)
    return t, np.einsum("nij,nj->ni", rotation, np.asarray(run.deck_acceleration.values, dtype=float))


def deck_acceleration_metrics(run):
    """Vertical, horizontal and total deck acceleration at the mount (RMS, peak; m/s² and g)."""
    accel = deck_acceleration_world(run)
    if accel is None or len(accel[0]) == 0:
        return {}
    a = accel[1]
    return {
        "vertical": _acceleration_stats(a[:, 2]),
        "horizontal": _acceleration_stats(np.hypot(a[:, 0], a[:, 1])),
        "total": _acceleration_stats(np.linalg.norm(a, axis=1)),
        "samples": int(len(a)),
    }


def wave_elevation_metrics(run):
    """Significant wave height 4σ, RMS (σ) and peak |ζ| of the recorded wave elevation, m and ft."""
    if run.wave_elevation is None or len(run.wave_elevation.t) < 2:
        return {}
    zeta = np.asarray(run.wave_elevation.values, dtype=float)
    sigma = float(np.std(zeta))
    values = {
        "significant_height": 4 * sigma,
        "rms": sigma,
        "peak": float(np.max(np.abs(zeta - np.mean(zeta)))),
    }
    result = {f"{name}_m": value for name, value in values.items()}
    result.update({f"{name}_ft": value / METRES_PER_FOOT for name, value in values.items()})
    result["samples"] = int(len(zeta))
    return result


def sea_parameters(run):
    """The sea_state parameters of the run's metadata that shape the sea and the motion
    ({} without a scenario in the metadata), gravity from the shared section included."""
    sections = scenario_sections(run.metadata.get(RECORD_NAME, {}))
    own = dict(sections.get("sea_state", {}))
    shared = sections.get(SHARED_SECTION, {})
    if own and "gravity" in shared:
        own.setdefault("gravity", shared["gravity"])
    return {k: v for k, v in sorted(own.items()) if not k.startswith("imu_") and k not in NOT_SEA}


def _motion_fingerprint(run, span_s=10.0):
    """A key of the recorded deck motion over its first `span_s` (runs on one sea share it)."""
    if run.deck_position is None or run.deck_orientation is None:
        return None
    t = run.deck_position.t
    first = t <= t[0] + span_s if len(t) else t.astype(bool)
    rows = np.column_stack([t[first], run.deck_position.values[first], run.deck_orientation.values[first]])
    return hashlib.sha1(np.round(rows, 9).tobytes()).hexdigest()[:12]


def sea_metrics(run):
    """{'parameters', 'motion_model', 'key'}: the sea of the run (see sea_parameters); the key
    is a digest of the parameters, or of the recorded deck motion when the metadata has none."""
    parameters = sea_parameters(run)
    if parameters:
        key = hashlib.sha1(json.dumps(parameters, sort_keys=True, default=str).encode()).hexdigest()[:12]
    else:
        key = _motion_fingerprint(run)
    model = parameters.get("motion_model", "irregular" if parameters else None)
    return {"parameters": parameters, "motion_model": model, "key": key}


def controller_switches(run):
    """[{time_s, controller}] at each change of /arm/active_controller (the first included)."""
    if run.active_controller is None:
        return []
    switches, current = [], None
    for t, name in zip(run.active_controller.t, run.active_controller.values):
        if name != current:
            switches.append({"time_s": float(t), "controller": str(name)})
            current = name
    return switches


def diagnostic_events(run):
    """Every non-OK DiagnosticStatus: [{time_s, level, name, message, hardware_id, values}]."""
    if run.diagnostics is None:
        return []
    events = []
    for t, statuses in zip(run.diagnostics.t, run.diagnostics.values):
        for status in statuses:
            level = status["level"]
            if level == 0:
                continue
            events.append(
                {
                    "time_s": float(t),
                    "level": DIAGNOSTIC_LEVELS.get(level, str(level)),
                    "name": status["name"],
                    "message": status["message"],
                    "hardware_id": status["hardware_id"],
                    "values": {kv["key"]: kv["value"] for kv in status["values"]},
                }
            )
    return events


def is_watchdog_event(event):
    return "watchdog" in event["name"].lower() or "watchdog" in event["message"].lower()


def missing_states(run):
    """States the recording lacks: {'count', 'largest_gap_s', 'at_s'} of the /joint_states
    stamps against the run's own step (their median spacing); at_s, the stamp the widest
    gap follows, None when none is missing. The simulator stamps its
    states on the sim-time grid whatever the wall clock does (pauses, real-time jitter),
    so a gap is a state the recorder never got."""
    series = run.joint_position if run.joint_position is not None else run.joint_effort
    t = np.unique(np.asarray(series.t, dtype=float)) if series is not None else np.empty(0)
    if len(t) < 3:
        return {"count": 0, "largest_gap_s": 0.0, "at_s": None}
    spacing = np.diff(t)
    step = float(np.median(spacing))
    missing = np.rint(spacing / step).astype(int) - 1
    widest, count = int(np.argmax(spacing)), int(missing[missing > 0].sum())
    return {
        "count": count,
        "largest_gap_s": float(spacing[widest]),
        "at_s": float(t[widest]) if count else None,
    }


def command_gaps(series, step):
    """Where a controller's commands stop for a while (killed, restarted): {'count': states
    not answered between its first and last command, 'largest_gap_s', 'at_s'} from the
    stamps of its /controllers/<name>/joint_torque (each answers the state of its stamp)
    against the simulator's step `step` [s]."""
    t = np.unique(np.asarray(series.t, dtype=float))
    if len(t) < 2 or not step:
        return {"count": 0, "largest_gap_s": 0.0, "at_s": None}
    spacing = np.diff(t)
    missing = np.rint(spacing / step).astype(int) - 1
    widest, count = int(np.argmax(spacing)), int(missing[missing > 0].sum())
    return {
        "count": count,
        "largest_gap_s": float(spacing[widest]),
        "at_s": float(t[widest]) if count else None,
    }


def _state_step(run):
    series = run.joint_position if run.joint_position is not None else run.joint_effort
    t = np.unique(np.asarray(series.t, dtype=float)) if series is not None else np.empty(0)
    return float(np.median(np.diff(t))) if len(t) >= 3 else 0.0


def missing_states_text(missing):
    """The `missing_states` entry as a phrase, or '' when none is missing."""
    if not missing["count"]:
        return ""
    return (
        f"{missing['count']} states missing from /joint_states (widest gap {missing['largest_gap_s']:.3f} s "
        f"after t = {missing['at_s']:.3f} s)"
    )


def actuator_metrics(run):
    """Per hydraulic joint of /arm/actuators: the chamber pressures' range [bar abs], the
    valve current's peak and RMS [mA], the peak cylinder force [kN]; {} when not recorded."""
    if run.actuator_position is None:
        return {}
    names = run.actuator_position.names
    position, effort = np.asarray(run.actuator_position.values), np.asarray(run.actuator_effort.values)
    out = {}
    for i, name in enumerate(names):
        joint, _, entry = name.rpartition("/")
        values = out.setdefault(joint, {})
        if entry in ("pressure_a", "pressure_b"):
            values[f"{entry}_bar"] = {
                "min": float(position[:, i].min()) / 1e5,
                "max": float(position[:, i].max()) / 1e5,
            }
        elif entry == "spool":
            values["current_mA"] = {
                "peak": float(np.abs(effort[:, i]).max()),
                "rms": float(np.sqrt(np.mean(effort[:, i] ** 2))),
            }
        elif entry == "cylinder":
            values["force_peak_kN"] = float(np.abs(effort[:, i]).max()) / 1e3
    return out


def command_delay_steps(run):
    """The simulator's command_delay_steps of the run (its own section over the shared
    one), None when the metadata does not say (a run from before the parameter, or a
    recorder started without the scenario)."""
    sections = scenario_sections(run.metadata.get(RECORD_NAME, {}))
    for section in ("simulator", SHARED_SECTION):
        value = sections.get(section, {}).get("command_delay_steps")
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    return None


def run_metrics(run):
    """The metrics.json entry of one RunSeries."""
    events = diagnostic_events(run)
    timed = [s for s in (run.tip_deck, run.tip_world, run.joint_effort) if s is not None]
    span = timed[0].t if timed else None
    meta = run.metadata.get("shipsim_run", {})
    limits = effort_limits(run.robot_description)
    return {
        "file": run.path,
        "truncated": run.truncated,
        "seed": meta.get("seed") or None,
        "git_commit": meta.get("git_commit"),
        "duration_s": float(span[-1] - span[0]) if span is not None and len(span) > 1 else 0.0,
        "missing_states": missing_states(run),
        "message_counts": run.counts,
        "tip_error": tip_error_metrics(run),
        "torque": {
            "applied": torque_metrics(run.joint_effort, limits) if run.joint_effort is not None else {},
            "commands": {
                name: torque_metrics(s, limits, applied=False) for name, s in run.controller_torque.items()
            },
            "effort_rms_Nm": effort_rms(run.joint_effort),
            "command_gaps": {
                name: command_gaps(s, _state_step(run)) for name, s in run.controller_torque.items()
            },
        },
        "ship_motion": ship_motion_metrics(run),
        "deck_acceleration": deck_acceleration_metrics(run),
        "wave_elevation": wave_elevation_metrics(run),
        "sea": sea_metrics(run),
        "actuators": actuator_metrics(run),
        "controller_switches": controller_switches(run),
        "command_delay_steps": command_delay_steps(run),
        "watchdog_events": [e for e in events if is_watchdog_event(e)],
        "diagnostic_events": events,
    }
