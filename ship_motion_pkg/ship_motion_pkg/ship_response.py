"""Ship response: complex RAOs per DOF from one of three sources behind one interface.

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
from pathlib import Path

from shipsim_common.node_main import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, ParameterSpec, resolve

from ship_motion_pkg.vessels import VESSELS

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
RAO_SOURCES = ("parametric", "mss", "table")

RESPONSE_PARAMETERS = [
    ParameterSpec("vessel", "frigate",
                  "Hull for the parametric RAOs: a row of the paper's Table 3, or 'custom' "
                  "(then ship_length, ship_beam, ship_draught, block_coefficient and "
                  "metacentric_height must all be given)",
                  choices=tuple(VESSELS) + ("custom",)),
    ParameterSpec("rao_source", "parametric",
                  "Where the RAOs come from: 'parametric' (closed form from the hull "
                  "dimensions), 'mss' (an MSS vessel .mat file in rao_file) or 'table' "
                  "(a CSV RAO table in rao_file, format in rao_table)",
                  choices=RAO_SOURCES),
    ParameterSpec("rao_file", "", "Path of the RAO file for rao_source 'mss' or 'table'; unused otherwise"),
    ParameterSpec("ship_length", 0.0, "Hull length L [m] for the parametric RAOs; 0 = the vessel preset's",
                  minimum=0.0, maximum=500.0),
    ParameterSpec("ship_beam", 0.0, "Hull beam B [m] for the parametric RAOs; 0 = the vessel preset's",
                  minimum=0.0, maximum=100.0),
    ParameterSpec("ship_draught", 0.0, "Hull draught T [m] for the parametric RAOs; 0 = the vessel preset's",
                  minimum=0.0, maximum=30.0),
    ParameterSpec("block_coefficient", 0.0,
                  "Block coefficient C_b = displaced volume / (L·B·T); 0 = the vessel preset's",
                  minimum=0.0, maximum=0.95),
    ParameterSpec("waterplane_coefficient", 0.0,
                  "Waterplane coefficient C_wp = waterplane area / (L·B), in [C_b, 0.98]; "
                  "0 = the estimate (1 + 2·C_b)/3",
                  minimum=0.0, maximum=0.98),
    ParameterSpec("metacentric_height", 0.0, "Transverse metacentric height GM [m]; 0 = the vessel preset's",
                  minimum=0.0, maximum=20.0),
    ParameterSpec("roll_gyration_ratio", 0.4,
                  "Roll radius of gyration (with added inertia) over beam, r44/B; sets the "
                  "natural roll period 2π·r44/√(g·GM)",
                  minimum=0.2, maximum=0.6),
    ParameterSpec("roll_damping_ratio", 0.1,
                  "Linearised roll damping ratio ζ (viscous + wave); the roll RAO peak is about slope/(2ζ)",
                  minimum=0.0, maximum=1.0, min_exclusive=True),
]

_HULL_PARAMETERS = {"ship_length": "length", "ship_beam": "beam", "ship_draught": "draught",
                    "block_coefficient": "block_coefficient", "metacentric_height": "metacentric_height"}


class ShipResponse:
    """Base of every RAO source; see the module docstring for the contract."""

    def transfer(self, omega, relative_heading, speed):
        """Complex RAOs, shape (len(omega), 6), DOF order `DOF_NAMES`."""
        raise NotImplementedError


def _parametric(params):
    from ship_motion_pkg.rao_parametric import ParametricResponse

    vessel = params["vessel"]
    preset = VESSELS.get(vessel)
    hull = {}
    for parameter, field in _HULL_PARAMETERS.items():
        value = params[parameter]
        if value == 0.0:
            if preset is None:
                raise ParameterError(parameter, "must be > 0 when vessel is 'custom'")
            value = getattr(preset, field)
        hull[field] = value
    try:
        return ParametricResponse(**hull, roll_damping_ratio=params["roll_damping_ratio"],
                                  roll_gyration_ratio=params["roll_gyration_ratio"],
                                  waterplane_coefficient=params["waterplane_coefficient"])
    except ValueError as error:
        raise ParameterError("waterplane_coefficient", str(error)) from None


def _rao_file(params):
    path = params["rao_file"]
    if not path:
        raise ParameterError("rao_file", f"needs a path when rao_source is '{params['rao_source']}'")
    path = Path(path).expanduser()
    if not path.is_file():
        raise ConfigurationError(f"rao_file '{path}': no such file")
    return path


def load_ship_response(params):
    """The ShipResponse that `params` (names of RESPONSE_PARAMETERS, others ignored) selects.

    Raises ParameterError naming the parameter, or ConfigurationError naming the file,
    with one line saying what is wrong.
    """
    names = {spec.name for spec in RESPONSE_PARAMETERS}
    params = resolve(RESPONSE_PARAMETERS, {k: v for k, v in dict(params).items() if k in names})
    source = params["rao_source"]
    if source == "parametric":
        return _parametric(params)
    if source == "mss":
        from ship_motion_pkg.rao_mss import load_mss_response
        return load_mss_response(_rao_file(params))
    from ship_motion_pkg.rao_table import load_table_response
    return load_table_response(_rao_file(params))
