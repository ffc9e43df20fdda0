"""The parameters a node's own sections of its --params-file files set (pure: no rclpy).

ROS hands a node the keys of a params file's wildcard sections (`/**`) and of its own
section, the one keyed by its fully qualified name (the leading '/' optional, so
`simulator` and `/simulator` are both the section of the node /simulator). A key of its
own section that the node does not declare is dropped without a word; naming those keys
lets the node refuse them as the in-process runner does (scenario.node_parameters).
"""

import yaml

PARAMETERS_KEY = "ros__parameters"


def params_file_paths(argv):
    """The PATH of every `--params-file PATH` inside the --ros-args sections of `argv`."""
    paths = []
    in_ros_arguments = False
    tokens = iter(argv)
    for token in tokens:
        if token == "--ros-args":
            in_ros_arguments = True
        elif token == "--":  # rcl: the end of a --ros-args section
            in_ros_arguments = False
        elif in_ros_arguments and token == "--params-file":
            path = next(tokens, None)
            if path is not None:
                paths.append(path)
    return paths


def own_section_parameters(document, fully_qualified_name):
    """[(section as written, parameter name)] of the parsed params file `document` for the
    node `fully_qualified_name` (e.g. '/simulator'); nested parameters as 'a.b'.

    Only sections naming the node exactly count: wildcard sections (`/**`, `/**/name`)
    carry keys shared by many nodes, which a node may rightly not declare.
    """
    found = []
    for path, parameters in _sections(document, ()):
        if "/" + "/".join(part.strip("/") for part in path) == fully_qualified_name:
            found += [("/".join(path), name) for name in _flattened(parameters, "")]
    return found


def own_parameters_in_files(paths, fully_qualified_name):
    """[(file, section, parameter name)] of the own sections in the params files `paths`.

    A file that cannot be read or parsed is skipped: rcl has refused it before a node exists.
    """
    found = []
    for path in paths:
        try:
            with open(path) as stream:
                document = yaml.safe_load(stream)
        except (OSError, yaml.YAMLError):
            continue
        if isinstance(document, dict):
            found += [
                (path, section, name)
                for section, name in own_section_parameters(document, fully_qualified_name)
            ]
    return found


def _sections(mapping, path):
    # A node's key may be split over levels (`/ns:` then `node:`), as rcl's parser allows.
    for key, body in mapping.items():
        if not isinstance(body, dict):
            continue
        if PARAMETERS_KEY in body:
            if isinstance(body[PARAMETERS_KEY], dict):
                yield path + (str(key),), body[PARAMETERS_KEY]
        else:
            yield from _sections(body, path + (str(key),))


def _flattened(parameters, prefix):
    for key, value in parameters.items():
        if isinstance(value, dict):
            yield from _flattened(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}"
