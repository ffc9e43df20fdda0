"""ament_python package controllers_pkg.

Executables are launchers installed as data files into lib/controllers_pkg/, so a stock
`ros2 run controllers_pkg <exe>` finds them after colcon build and after a pip install alike
(a wheel ignores setup.cfg's install_scripts, so console_scripts would land in bin/).
"""

import os

from setuptools import find_packages, setup

PACKAGE = "controllers_pkg"
EXECUTABLES = {
    "pd": "controllers_pkg.pd_node:main",
    "rlc": "controllers_pkg.rlc_node:main",
    "adaptive_rlc": "controllers_pkg.adaptive_rlc_node:main",
    "ship_ff": "controllers_pkg.ship_ff_node:main",
    "gravity_hold": "controllers_pkg.gravity_hold_node:main",
    "pd_design": "controllers_pkg.design_command:main",
    "rlc_design": "controllers_pkg.rlc_design_command:main",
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
    description="Joint torque controllers (PD, RLC, adaptive RLC, ship-motion feedforward, gravity hold).",
    license="MIT",
)
