"""ament_python package bringup_scripts.

Executables are launchers installed as data files into lib/bringup_scripts/, so a stock
`ros2 run bringup_scripts <exe>` finds them after colcon build and after a pip install alike
(a wheel ignores setup.cfg's install_scripts, so console_scripts would land in bin/).
"""

import os

from setuptools import find_packages, setup

PACKAGE = "bringup_scripts"
EXECUTABLES = {
    "run_inprocess": "bringup_scripts.inprocess_runner:main",
    "demo": "bringup_scripts.demo_command:main",
    "bringup": "bringup_scripts.bringup_command:main",
    "ctl": "bringup_scripts.ctl_command:main",
    "campaign": "bringup_scripts.campaign.command:main",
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
    package_data={PACKAGE: ["models/*", "scenarios/*", "campaigns/*"]},
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("lib/" + PACKAGE, launchers()),
        ("share/" + PACKAGE + "/launch", ["launch/shipsim.launch.py"]),
        ("share/" + PACKAGE + "/foxglove", ["foxglove/shipsim.json"]),
    ]
    + share_files("models")
    + share_files("scenarios")
    + share_files("campaigns"),
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Shipboard manipulator simulator maintainers",
    maintainer_email="maintainers@shipsim.dev",
    description="Scenarios, the in-process runner, the demo and the venv launcher.",
    license="MIT",
    # Console scripts: the venv stand-in for `ros2 run` (ros2cli is not on PyPI), and
    # short names for the bringup, the control command and campaigns.
    entry_points={
        "console_scripts": [
            "shipsim-run = bringup_scripts.run_command:main",
            "shipsim-bringup = bringup_scripts.bringup_command:main",
            "shipsim-ctl = bringup_scripts.ctl_command:main",
            "shipsim-campaign = bringup_scripts.campaign.command:main",
        ]
    },
)
