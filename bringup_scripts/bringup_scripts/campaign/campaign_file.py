"""Campaign files: a base scenario and the axes to sweep, as a grid or an explicit list.

Axis names, what they set and their allowed values come from the nodes' ParameterSpec
tables; the format is described in docs/campaigns.md.
"""

import itertools
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from controllers_pkg.controller_core import controller_parameters
from controllers_pkg.laws import CONTROLLER_NAMES
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, ParameterSpec

from bringup_scripts.scenario import SHARED, load_scenario, scenario_path

CONTROLLER, DURATION = "controller", "duration"
UNITS = {"rad": 1.0, "deg": math.pi / 180.0}
KEYS = ("name", "description", "scenario", "duration", "set", "grid", "cases")
# Sea-state parameters that sea_state ignores unless sea_state is -1 (ship_motion.wave_spectrum).
SEA_STATE_OVERRIDDEN = ("significant_wave_height", "wave_period", "period_kind", "wind_speed")


def section_table(section: str) -> list[ParameterSpec]:
    """The ParameterSpec table of the node reading scenario section `section`."""
    if section == "sea_state":
        return SEA_STATE_PARAMETERS
    if section == "simulator":
        return SIMULATOR_PARAMETERS
    if section in CONTROLLER_NAMES:
        return controller_parameters(section)
    raise ConfigurationError(
        f"unknown section '{section}'; known: sea_state, simulator, {', '.join(CONTROLLER_NAMES)}"
    )


def _tables():
    return [SEA_STATE_PARAMETERS, SIMULATOR_PARAMETERS] + [controller_parameters(c) for c in CONTROLLER_NAMES]


@dataclass(frozen=True)
class Axis:
    """What a name in a campaign file sets: `section` of the scenario ('/**' for a shared
    key, None for the controller and the duration) and `parameter`, checked by `specs`."""

    name: str
    section: str | None
    parameter: str
    specs: tuple

    def coerce(self, value):
        """`value` as the parameter's type, checked against every table that reads it."""
        if self.name == CONTROLLER:
            if value not in CONTROLLER_NAMES:
                raise ConfigurationError(
                    f"axis 'controller': {value!r} is not one of {', '.join(CONTROLLER_NAMES)}"
                )
            return value
        if self.name == DURATION:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise ConfigurationError(f"axis 'duration': {value!r} is not a positive number of seconds")
            return float(value)
        try:
            coerced = [spec.coerce(value) for spec in self.specs]
        except ParameterError as error:
            raise ConfigurationError(f"axis '{self.name}': {error}") from None
        return coerced[0]


def axis(name: str, base: dict) -> Axis:
    """The Axis `name` of a campaign on the scenario `base` (see docs/campaigns.md):
    `controller`, `duration`, `section.parameter`, or a bare parameter name: a shared key
    of the base's `/**` section, else a sea_state parameter, else a simulator one."""
    if not isinstance(name, str) or not name:
        raise ConfigurationError(f"axis {name!r}: a name is a non-empty string")
    if name in (CONTROLLER, DURATION):
        return Axis(name, None, name, ())
    section, dot, parameter = name.rpartition(".")
    if dot:
        specs = [s for s in section_table(section) if s.name == parameter]
        if not specs:
            raise ConfigurationError(
                f"axis '{name}': '{parameter}' is not a parameter of section '{section}'"
            )
        return Axis(name, section, parameter, tuple(specs))
    if name in base.get(SHARED, {}):
        specs = [s for table in _tables() for s in table if s.name == name]
        if specs:
            return Axis(name, SHARED, name, tuple(specs))
    for section, table in (("sea_state", SEA_STATE_PARAMETERS), ("simulator", SIMULATOR_PARAMETERS)):
        specs = [s for s in table if s.name == name]
        if specs:
            return Axis(name, section, name, tuple(specs))
    owners = [c for c in CONTROLLER_NAMES if any(s.name == name for s in controller_parameters(c))]
    if owners:
        raise ConfigurationError(
            f"axis '{name}': a controller parameter; name the controller's section (e.g. {owners[0]}.{name})"
        )
    raise ConfigurationError(
        f"axis '{name}': unknown; an axis is controller, duration, a sea_state or simulator parameter, "
        "or section.parameter"
    )


def _number(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigurationError(f"{what}: {value!r} is not a finite number")
    return value


def axis_values(name: str, spec: Any) -> list:
    """The values of axis `name` as written: a list, a range {from, to, step} (to included),
    either with `unit: deg` (converted to rad), or one value."""
    unit = 1.0
    if isinstance(spec, dict):
        unknown = sorted(set(spec) - {"from", "to", "step", "values", "unit"})
        if unknown:
            raise ConfigurationError(
                f"axis '{name}': unknown key '{unknown[0]}' (from, to, step, values, unit)"
            )
        if "unit" in spec:
            if spec["unit"] not in UNITS:
                raise ConfigurationError(
                    f"axis '{name}': unit {spec['unit']!r} is not one of {', '.join(UNITS)}"
                )
            unit = UNITS[spec["unit"]]
        if "values" in spec:
            if {"from", "to", "step"} & set(spec):
                raise ConfigurationError(f"axis '{name}': give either values or from/to/step")
            values = spec["values"] if isinstance(spec["values"], list) else [spec["values"]]
        else:
            if "from" not in spec or "to" not in spec:
                raise ConfigurationError(f"axis '{name}': a range needs from and to (and step, default 1)")
            start = _number(spec["from"], f"axis '{name}' from")
            stop = _number(spec["to"], f"axis '{name}' to")
            step = _number(spec.get("step", 1), f"axis '{name}' step")
            if step <= 0:
                raise ConfigurationError(f"axis '{name}': step {step!r} must be > 0")
            count = math.floor((stop - start) / step + 1e-9) + 1
            values = [start + k * step for k in range(max(count, 0))]
    elif isinstance(spec, list):
        values = spec
    else:
        values = [spec]
    if unit != 1.0:
        values = [_number(v, f"axis '{name}'") * unit for v in values]
    if not values:
        raise ConfigurationError(f"axis '{name}': no values (an empty grid)")
    return values


@dataclass(frozen=True)
class Campaign:
    """A parsed, checked campaign: the base scenario and the cases' axis values in order."""

    name: str
    path: Path
    scenario: str
    base: dict
    duration: float | None
    fixed: dict  # axis name -> value, for every case
    points: list  # [{axis name: value}] one per case, in campaign order
    axes: dict  # axis name -> Axis, every one named in set, grid and cases

    @property
    def swept(self) -> list:
        """The names of the axes whose value changes between cases, in the file's order."""
        return [n for n in self.axes if len({repr(p.get(n)) for p in self.points}) > 1]


def campaign_path(name_or_path) -> Path:
    """A path as given, or the packaged campaign `<name>.yaml`."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") and path.exists():
        return path
    folder = resources.files("bringup_scripts") / "campaigns"
    packaged = folder / f"{name_or_path}.yaml"
    if packaged.is_file():
        return Path(str(packaged))
    known = sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".yaml"))
    raise ConfigurationError(
        f"campaign '{name_or_path}' is neither a YAML file nor one of: {', '.join(known)}"
    )


def _mapping(document, key):
    value = document.get(key) or {}
    if not isinstance(value, dict):
        raise ConfigurationError(f"'{key}' must be a mapping of axis names to values")
    return value


def _base_scenario(text, path):
    if not isinstance(text, str) or not text:
        raise ConfigurationError("'scenario' (the base scenario: a packaged name or a YAML path) is needed")
    relative = path.parent / text
    return str(relative) if relative.suffix in (".yaml", ".yml") and relative.exists() else text


def load_campaign(name_or_path) -> Campaign:
    """The Campaign of a file or packaged name; ConfigurationError (one line) for bad input."""
    path = campaign_path(name_or_path)
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ConfigurationError(f"campaign {path}: {error}") from None
    if not isinstance(document, dict):
        raise ConfigurationError(f"campaign {path}: not a mapping")
    unknown = sorted(set(document) - set(KEYS))
    if unknown:
        raise ConfigurationError(f"campaign {path}: unknown key '{unknown[0]}' (known: {', '.join(KEYS)})")
    scenario = _base_scenario(document.get("scenario"), path)
    scenario_path(scenario)  # refuses an unknown one
    base = load_scenario(scenario)
    axes = {}

    def checked(name, value):
        axes.setdefault(name, axis(name, base))
        return axes[name].coerce(value)

    duration = document.get("duration")
    if duration is not None:
        duration = checked(DURATION, duration)
        axes.pop(DURATION)
    fixed = {name: checked(name, value) for name, value in _mapping(document, "set").items()}
    grid = _mapping(document, "grid")
    grid_values = [[checked(name, v) for v in axis_values(name, spec)] for name, spec in grid.items()]
    listed = document.get("cases")
    if listed is not None:
        if not isinstance(listed, list) or not all(isinstance(c, dict) for c in listed):
            raise ConfigurationError("'cases' must be a list of mappings of axis names to values")
        if not listed:
            raise ConfigurationError("'cases' is empty: no case to run")
    listed = [{name: checked(name, value) for name, value in case.items()} for case in listed or [{}]]
    points = [
        {**fixed, **case, **dict(zip(grid, combination))}
        for case in listed
        for combination in itertools.product(*grid_values)
    ]
    if not grid and document.get("cases") is None:
        raise ConfigurationError("the campaign has neither 'grid' nor 'cases': nothing to sweep")
    return Campaign(
        str(document.get("name") or path.stem), path, scenario, base, duration, fixed, points, axes
    )
