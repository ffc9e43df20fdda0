"""Scenario YAML files: ROS 2 parameter files that every node of a run reads.

`/**: ros__parameters:` holds keys shared by all nodes, a section per node name
(`sea_state`, `simulator`, `pd`, ...) the rest. The in-process runner reads the same file
through `node_parameters`, so a scenario means the same thing in both worlds.
"""

from importlib import resources
from pathlib import Path

import yaml

from shipsim_common.errors import ConfigurationError

SHARED = "/**"


def scenario_path(name_or_path):
    """A path as given, or the packaged scenario `<name>.yaml`."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") and path.exists():
        return path
    packaged = resources.files("bringup_scripts") / "scenarios" / f"{name_or_path}.yaml"
    if packaged.is_file():
        return Path(str(packaged))
    known = sorted(
        p.name[:-5]
        for p in (resources.files("bringup_scripts") / "scenarios").iterdir()
        if p.name.endswith(".yaml")
    )
    raise ConfigurationError(
        f"scenario '{name_or_path}' is neither a YAML file nor one of: {', '.join(known)}"
    )


def load_scenario(name_or_path):
    """The parsed parameter file: {node name or '/**': {parameter: value}}."""
    path = scenario_path(name_or_path)
    try:
        document = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as error:
        raise ConfigurationError(f"scenario {path}: {error}") from None
    sections = {}
    for node, body in document.items():
        if not isinstance(body, dict) or not isinstance(body.get("ros__parameters", {}), dict):
            raise ConfigurationError(f"scenario {path}: section '{node}' needs a 'ros__parameters' mapping")
        sections[node] = dict(body.get("ros__parameters") or {})
    return sections


def node_parameters(scenario, node, known):
    """Parameters of `node`: shared keys it knows (in `known`) overlaid by its own section."""
    shared = {k: v for k, v in scenario.get(SHARED, {}).items() if k in known}
    return {**shared, **scenario.get(node, {})}


def write_scenario_with(name_or_path, changes, path):
    """Write to `path` the scenario file `name_or_path` with `changes` ({section:
    {parameter: value}}) set in those sections (made if missing); return `path`.

    The values go into the sections, not onto `-p`: ROS gives a node's own section of a
    params file precedence over `-p` (a wildcard rule), so `-p` would lose to them.
    """
    document = yaml.safe_load(scenario_path(name_or_path).read_text())
    for section, values in changes.items():
        document.setdefault(section, {}).setdefault("ros__parameters", {}).update(values)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(document, sort_keys=False))
    return path
