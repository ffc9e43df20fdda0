"""ament_python package ship_motion_pkg.

Executables are launchers installed as data files into lib/ship_motion_pkg/, so a stock
`ros2 run ship_motion_pkg <exe>` finds them after colcon build and after a pip install alike
(a wheel ignores setup.cfg's install_scripts, so console_scripts would land in bin/).
"""

import os

from setuptools import find_packages, setup

PACKAGE = "ship_motion_pkg"
EXECUTABLES = {
    "sea_state": "ship_motion_pkg.sea_state_node:main",
    "sea_stats": "ship_motion_pkg.stats_command:main",
}


def launchers():
    folder = os.path.join("build", "launchers")
    os.makedirs(folder, exist_ok=True)
    paths = []
    for exe, target in EXECUTABLES.items():
        module, function = target.split(":")
        path = os.path.join(folder, exe)
        with open(path, "w") as f:
            f.write(
                f"#!/usr/bin/env python3\nimport sys\nfrom {module} import {function}\nsys.exit({function}())\n"
            )
        os.chmod(path, 0o755)
        paths.append(path)
    return paths


def share_files(folder):
    out = []
    for root, _, files in os.walk(os.path.join(PACKAGE, folder)):
        rel = os.path.relpath(root, PACKAGE)
        out.append((os.path.join("share", PACKAGE, rel), [os.path.join(root, f) for f in files]))
    return out


setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={PACKAGE: ["models/*", "scenarios/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("lib/" + PACKAGE, launchers()),
    ]
    + share_files("models")
    + share_files("scenarios"),
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Shipboard manipulator simulator maintainers",
    maintainer_email="maintainers@shipsim.dev",
    description="Wave spectra, ship response (RAOs) and 6-DOF deck motion; the sea_state node.",
    license="MIT",
)
