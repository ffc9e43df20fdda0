"""Each *_pkg is a real ament_python package that colcon-ros and a ROS install accept."""

import re

import pytest
from catkin_pkg.package import parse_package

from conftest import PACKAGES, ROOT
from workspace_layout import executables

ROSDEP_KEYS = re.compile(r"^(python3-[a-z0-9-]+|pinocchio)$")
# Jazzy packages the venv lacks (ros2 launch is not on PyPI; the launch file needs them).
ROS_ONLY = {"launch", "launch_ros"}


@pytest.mark.parametrize("package", PACKAGES)
def test_package_xml_is_format_3_ament_python_with_parsable_maintainer(package):
    manifest = parse_package(str(ROOT / package / "package.xml"))
    assert manifest.package_format == 3 and manifest.name == package
    assert manifest.get_build_type() == "ament_python"
    assert all(re.fullmatch(r"[^@\s]+@[^@\s]+\.[a-z]+", m.email) for m in manifest.maintainers)
    assert (ROOT / package / "resource" / package).is_file()
    assert (ROOT / package / package / "__init__.py").is_file()
    setup_cfg = (ROOT / package / "setup.cfg").read_text()
    assert f"install_scripts=$base/lib/{package}" in setup_cfg


@pytest.mark.parametrize("package", PACKAGES)
def test_exec_depends_are_real(package):
    """Every exec_depend is a package of ours, a ROS package the venv provides, or a rosdep key."""
    import os

    prefix = os.environ["AMENT_PREFIX_PATH"].split(os.pathsep)[0]
    manifest = parse_package(str(ROOT / package / "package.xml"))
    for dep in manifest.exec_depends:
        known = (
            dep.name in PACKAGES
            or ROSDEP_KEYS.match(dep.name)
            or dep.name in ROS_ONLY
            or os.path.exists(
                os.path.join(prefix, "share", "ament_index", "resource_index", "packages", dep.name)
            )
        )
        assert known, f"{package}: exec_depend {dep.name} is neither ours, in {prefix}, nor a rosdep key"


@pytest.mark.parametrize("package", PACKAGES)
def test_executables_point_at_existing_main_functions(package):
    import importlib

    for exe, target in executables(package).items():
        module, function = target.split(":")
        assert callable(getattr(importlib.import_module(module), function)), f"{package}/{exe} -> {target}"
