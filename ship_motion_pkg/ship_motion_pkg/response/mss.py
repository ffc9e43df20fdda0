"""Motion RAOs from an MSS vessel file (Fossen's Marine Systems Simulator, `vessel` struct).

More in docs/ship_motion.md (ship_motion_pkg.response.mss).
"""

import numpy as np
import scipy.io
from shipsim_common.errors import ConfigurationError

from ship_motion_pkg.response.grid import RaoGrid

MSS_TO_CONTRACT = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])


def _field(struct, name, path):
    try:
        return getattr(struct, name)
    except AttributeError:
        raise ConfigurationError(f"rao_file '{path}': not an MSS vessel file (no field '{name}')") from None


def _vector(value, name, path):
    array = np.atleast_1d(np.asarray(value, dtype=float)).ravel()
    if array.size == 0 or not np.all(np.isfinite(array)):
        raise ConfigurationError(f"rao_file '{path}': {name} is empty or not finite")
    if array.size > 1 and not np.all(np.diff(array) > 0):
        raise ConfigurationError(f"rao_file '{path}': {name} is not strictly increasing")
    return array


def load_mss_response(path):
    """A RaoGrid from the MSS .mat file at `path`; ConfigurationError naming the file."""
    try:
        contents = scipy.io.loadmat(str(path), squeeze_me=True, struct_as_record=False)
    except Exception as error:  # scipy raises several types for unreadable files
        raise ConfigurationError(f"rao_file '{path}': not a readable .mat file ({error})") from None
    if "vessel" not in contents:
        raise ConfigurationError(f"rao_file '{path}': not an MSS vessel file (no variable 'vessel')")
    vessel = contents["vessel"]
    rao = _field(vessel, "motionRAO", path)
    omega = _vector(_field(rao, "w", path), "motionRAO.w", path)
    if omega.size < 2:
        raise ConfigurationError(f"rao_file '{path}': motionRAO.w needs at least 2 frequencies")
    beta = _vector(_field(vessel, "headings", path), "headings", path)
    speeds = _vector(_field(vessel, "velocities", path), "velocities", path)
    amplitudes, phases = (np.atleast_1d(_field(rao, name, path)) for name in ("amp", "phase"))
    for name, cell in (("amp", amplitudes), ("phase", phases)):
        if cell.dtype != object or cell.size != 6:
            raise ConfigurationError(
                f"rao_file '{path}': motionRAO.{name} holds {cell.size} arrays, "
                "needs a cell of 6 (one per DOF)"
            )
    shape = (omega.size, beta.size)
    values = np.empty(shape + (speeds.size, 6), dtype=complex)
    for dof in range(6):
        try:
            amp = np.asarray(amplitudes[dof], dtype=float)
            phase = np.asarray(phases[dof], dtype=float)
        except (TypeError, ValueError):
            raise ConfigurationError(
                f"rao_file '{path}': motionRAO amp/phase for DOF {dof + 1} are not numeric arrays"
            ) from None
        amp, phase = (a.reshape(a.shape + (1,) * (3 - a.ndim)) for a in (amp, phase))
        if amp.shape[:2] != shape or phase.shape != amp.shape or amp.shape[2] < speeds.size:
            raise ConfigurationError(
                f"rao_file '{path}': motionRAO amp/phase for DOF {dof + 1} have shape {amp.shape}, "
                f"need ({omega.size}, {beta.size}, >= {speeds.size}) for (w, headings, velocities)"
            )
        amp, phase = amp[:, :, : speeds.size], phase[:, :, : speeds.size]
        if not (np.all(np.isfinite(amp)) and np.all(np.isfinite(phase))):
            raise ConfigurationError(f"rao_file '{path}': motionRAO for DOF {dof + 1} holds NaN or inf")
        values[..., dof] = MSS_TO_CONTRACT[dof] * amp * np.exp(1j * phase)
    mu = np.mod(-beta, 2.0 * np.pi)
    if np.unique(np.round(mu, 9)).size != mu.size:
        raise ConfigurationError(f"rao_file '{path}': headings repeat modulo 360°")
    return RaoGrid(omega, mu, speeds, values, source=f"rao_file '{path}'")
