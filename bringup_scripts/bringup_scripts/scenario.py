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


class _UniqueKeyLoader(yaml.SafeLoader):
    """safe_load, refusing a key given twice in one mapping (YAML keeps the last silently)."""


def _unique_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"duplicate key {key!r} (line {key_node.start_mark.line + 1})",
                key_node.start_mark,
            )
        seen.add(key)
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _unique_mapping)


def load_scenario(name_or_path):
    """The parsed parameter file: {node name or '/**': {parameter: value}}; ConfigurationError
    (one line) for a file that is not YAML, repeats a key, or is not made of node sections."""
    path = scenario_path(name_or_path)
    try:
        document = yaml.load(path.read_text(), Loader=_UniqueKeyLoader) or {}
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as error:
        problem = getattr(error, "problem", None)
        mark = getattr(error, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark is not None else ""
        text = f"{problem}{where}" if problem else " ".join(str(error).split())
        raise ConfigurationError(f"scenario {path}: not a readable YAML file: {text}") from None
    if not isinstance(document, dict):
        raise ConfigurationError(
            f"scenario {path}: expected a mapping of node sections ('/**', 'simulator', ...), "
            f"got {type(document).__name__}"
        )
    sections = {}
    for node, body in document.items():
        if not isinstance(body, dict) or not isinstance(body.get("ros__parameters", {}), dict):
            raise ConfigurationError(f"scenario {path}: section '{node}' needs a 'ros__parameters' mapping")
        sections[node] = dict(body.get("ros__parameters") or {})
    return sections


def check_scenario(sections, tables, path=""):
    """ConfigurationError (one line naming the section and parameter) unless every
    parameter of a section in `tables` ({node: ParameterSpec table}) is one of its own with
    an allowed value, and every '/**' key is some node's; sections of other nodes are
    left to those nodes."""
    import difflib

    from shipsim_common.parameter_spec import ParameterError, resolve

    prefix = f"scenario {path}: " if path else "scenario: "
    everyone = {spec.name for table in tables.values() for spec in table} | {"use_sim_time"}
    for key in sections.get(SHARED, {}):
        if key not in everyone:
            near = difflib.get_close_matches(str(key), sorted(everyone), n=1)
            hint = f" (did you mean {near[0]}?)" if near else ""
            raise ConfigurationError(f"{prefix}'{SHARED}' parameter {key!r} is no node's parameter{hint}")
    for node, table in tables.items():
        names = {spec.name for spec in table}
        own = {k: v for k, v in sections.get(node, {}).items() if k != "use_sim_time"}
        shared = {k: v for k, v in sections.get(SHARED, {}).items() if k in names}
        for key in own:
            if key not in names:
                near = difflib.get_close_matches(str(key), sorted(names), n=1)
                hint = f" (did you mean {near[0]}?)" if near else ""
                raise ConfigurationError(f"{prefix}section '{node}': {node} has no parameter {key!r}{hint}")
        try:
            resolve(table, {**shared, **own})
        except (ParameterError, ValueError, TypeError) as error:
            raise ConfigurationError(f"{prefix}section '{node}': {' '.join(str(error).split())}") from None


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
