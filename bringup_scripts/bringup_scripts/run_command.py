"""`shipsim-run <package> <executable> [args...]`: what `ros2 run` does, for the plain venv.

ros2cli is not on PyPI, so the venv has no `ros2` command. This finds
`<prefix>/lib/<package>/<executable>` through the ament index exactly as `ros2 run`
does and replaces itself with it, passing every argument (`--ros-args -r ... -p ...
--params-file ...`) through untouched. It also makes the venv a usable ament prefix by
putting it on AMENT_PREFIX_PATH, which the ROS wheels leave unset.
"""

import argparse
import os
import sys


def venv_prefix():
    return sys.prefix


def ament_environment(environ):
    """Return a copy of `environ` with the venv prefix on AMENT_PREFIX_PATH."""
    env = dict(environ)
    prefixes = [p for p in env.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    if venv_prefix() not in prefixes:
        prefixes.insert(0, venv_prefix())
    env["AMENT_PREFIX_PATH"] = os.pathsep.join(prefixes)
    return env


def find_executable(package, executable, environ):
    """Path of lib/<package>/<executable> in the first prefix that has the package."""
    for prefix in environ["AMENT_PREFIX_PATH"].split(os.pathsep):
        marker = os.path.join(prefix, "share", "ament_index", "resource_index", "packages", package)
        if os.path.exists(marker):
            path = os.path.join(prefix, "lib", package, executable)
            if os.access(path, os.X_OK):
                return path
            folder = os.path.join(prefix, "lib", package)
            found = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
            raise LookupError(
                f"no executable '{executable}' in package '{package}' (it has: {', '.join(found) or 'none'})"
            )
    raise LookupError(f"package '{package}' not found on AMENT_PREFIX_PATH")


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="shipsim-run",
        description="Start a node of this project from the venv, like `ros2 run <package> <executable>`.",
        epilog="Example: shipsim-run ship_motion_pkg sea_state --ros-args -p sea_state:=5 "
        "--params-file scenario.yaml   (this project's parameters accept -p h:=3 for a number)",
    )
    parser.add_argument("package")
    parser.add_argument("executable")
    parser.add_argument(
        "argv", nargs=argparse.REMAINDER, help="passed to the executable (e.g. --ros-args ...)"
    )
    args = parser.parse_args(argv)
    env = ament_environment(os.environ)
    # The launchers start with `/usr/bin/env python3`; put this interpreter first.
    env["PATH"] = os.pathsep.join([os.path.dirname(sys.executable), env.get("PATH", "")])
    try:
        path = find_executable(args.package, args.executable, env)
    except LookupError as error:
        print(f"shipsim-run: {error}", file=sys.stderr)
        return 2
    os.execve(path, [path] + args.argv, env)
