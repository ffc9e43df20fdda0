"""ament_python package shipsim_common: the library the nodes of the other packages share."""

from setuptools import find_packages, setup

PACKAGE = "shipsim_common"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="Shipboard manipulator simulator maintainers",
    maintainer_email="maintainers@shipsim.dev",
    description="Shared node plumbing: parameter specs with ranges, QoS of the contract topics, sim-time stamps, node main.",
    license="MIT",
)
