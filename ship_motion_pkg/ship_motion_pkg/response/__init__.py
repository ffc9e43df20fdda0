"""Ship response (RAOs): the contract (base), its sources and the registry that picks one.

`load_ship_response(params)` returns the ShipResponse that `rao_source` names, built by the
loader of LOADERS: parametric (closed form from the hull), mss (an MSS vessel .mat file,
mss), table (a CSV table, table); mss and table interpolate with grid.RaoGrid.
"""

from pathlib import Path

from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, ParameterSpec, resolve

from ship_motion_pkg.response.base import DOF_NAMES, ShipResponse
from ship_motion_pkg.response.grid import RaoGrid
from ship_motion_pkg.response.mss import load_mss_response
from ship_motion_pkg.response.parametric import ParametricResponse, parametric_response
from ship_motion_pkg.response.table import load_table_response
from ship_motion_pkg.vessels import VESSELS

__all__ = [
    "DOF_NAMES",
    "LOADERS",
    "RAO_SOURCES",
    "RESPONSE_PARAMETERS",
    "ParametricResponse",
    "RaoGrid",
    "ShipResponse",
    "load_mss_response",
    "load_ship_response",
    "load_table_response",
]


def _rao_file(params):
    path = params["rao_file"]
    if not path:
        raise ParameterError("rao_file", f"needs a path when rao_source is '{params['rao_source']}'")
    path = Path(path).expanduser()
    if not path.is_file():
        raise ConfigurationError(f"rao_file '{path}': no such file")
    return path


# {rao_source: loader(resolved response parameters) -> ShipResponse}
LOADERS = {
    "parametric": parametric_response,
    "mss": lambda params: load_mss_response(_rao_file(params)),
    "table": lambda params: load_table_response(_rao_file(params)),
}
RAO_SOURCES = tuple(LOADERS)

RESPONSE_PARAMETERS = [
    ParameterSpec(
        "vessel",
        "frigate",
        "Hull for the parametric RAOs: a row of the paper's Table 3, or 'custom' "
        "(then ship_length, ship_beam, ship_draught, block_coefficient and "
        "metacentric_height must all be given)",
        choices=tuple(VESSELS) + ("custom",),
    ),
    ParameterSpec(
        "rao_source",
        "parametric",
        "Where the RAOs come from: 'parametric' (closed form from the hull "
        "dimensions), 'mss' (an MSS vessel .mat file in rao_file) or 'table' "
        "(a CSV RAO table in rao_file, format in response.table)",
        choices=RAO_SOURCES,
    ),
    ParameterSpec("rao_file", "", "Path of the RAO file for rao_source 'mss' or 'table'; unused otherwise"),
    ParameterSpec(
        "ship_length",
        0.0,
        "Hull length L [m] for the parametric RAOs; 0 = the vessel preset's",
        minimum=0.0,
        maximum=500.0,
    ),
    ParameterSpec(
        "ship_beam",
        0.0,
        "Hull beam B [m] for the parametric RAOs; 0 = the vessel preset's",
        minimum=0.0,
        maximum=100.0,
    ),
    ParameterSpec(
        "ship_draught",
        0.0,
        "Hull draught T [m] for the parametric RAOs; 0 = the vessel preset's",
        minimum=0.0,
        maximum=30.0,
    ),
    ParameterSpec(
        "block_coefficient",
        0.0,
        "Block coefficient C_b = displaced volume / (L·B·T); 0 = the vessel preset's",
        minimum=0.0,
        maximum=0.95,
    ),
    ParameterSpec(
        "waterplane_coefficient",
        0.0,
        "Waterplane coefficient C_wp = waterplane area / (L·B), in [C_b, 0.98]; "
        "0 = the estimate (1 + 2·C_b)/3",
        minimum=0.0,
        maximum=0.98,
    ),
    ParameterSpec(
        "metacentric_height",
        0.0,
        "Transverse metacentric height GM [m]; 0 = the vessel preset's",
        minimum=0.0,
        maximum=20.0,
    ),
    ParameterSpec(
        "roll_gyration_ratio",
        0.4,
        "Roll radius of gyration (with added inertia) over beam, r44/B; sets the "
        "natural roll period 2π·r44/√(g·GM)",
        minimum=0.2,
        maximum=0.6,
    ),
    ParameterSpec(
        "roll_damping_ratio",
        0.1,
        "Linearised roll damping ratio ζ (viscous + wave); the roll RAO peak is about slope/(2ζ)",
        minimum=0.0,
        maximum=1.0,
        min_exclusive=True,
    ),
]


def load_ship_response(params):
    """The ShipResponse that `params` (names of RESPONSE_PARAMETERS, others ignored) selects.

    Raises ParameterError naming the parameter, or ConfigurationError naming the file,
    with one line saying what is wrong.
    """
    names = {spec.name for spec in RESPONSE_PARAMETERS}
    params = resolve(RESPONSE_PARAMETERS, {k: v for k, v in dict(params).items() if k in names})
    return LOADERS[params["rao_source"]](params)
