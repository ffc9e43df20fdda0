"""The path for a ROS 2 Jazzy install from apt: requirements-ros.txt holds only what apt
lacks (no ROS wheels), and every third-party import of a package is covered by a rosdep
key of its package.xml or by requirements-ros.txt; the docs give the steps."""

import pytest
from catkin_pkg.package import parse_package

from conftest import PACKAGES, ROOT

# import name -> rosdep key (apt) or the pip name in requirements-ros.txt
ROSDEP = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "sympy": "python3-sympy",
    "pinocchio": "pinocchio",
    "threadpoolctl": "python3-threadpoolctl",
    "launch": "launch",
    "launch_ros": "launch_ros",
}
# lz4 and zstandard (MCAP chunk compression) are dependencies of mcap, installed with it.
PIP_ONLY = {
    "mcap": "mcap",
    "mcap_ros2": "mcap-ros2-support",
    "rosbags": "rosbags",
    "lz4": "mcap",
    "zstandard": "mcap",
    "pyarrow": "pyarrow",  # not in Ubuntu 24.04's apt
    "ray": "ray",
}
ROS_MODULES = {
    "rclpy",
    "std_msgs",
    "std_srvs",
    "geometry_msgs",
    "nav_msgs",
    "sensor_msgs",
    "rosgraph_msgs",
    "diagnostic_msgs",
    "visualization_msgs",
    "builtin_interfaces",
    "rcl_interfaces",
    "ament_index_python",
    "rosidl_generator_type_description",
    "rosidl_runtime_py",
    "rosidl_parser",
    "rosidl_adapter",
    "rclpy_message_converter",
    "tf2_msgs",
    "action_msgs",
    "unique_identifier_msgs",
    "lifecycle_msgs",
    "type_description_interfaces",
    "service_msgs",
}


def requirements(path):
    pins = {}
    for line in path.read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, _, version = line.partition("==")
            pins[name.lower()] = version
    return pins


def test_requirements_ros_has_no_ros_wheels_and_the_same_pins():
    ros, full = requirements(ROOT / "requirements-ros.txt"), requirements(ROOT / "requirements.txt")
    assert ros and not [name for name in ros if name.startswith(("ros-", "ros2"))]
    assert {name: full.get(name) for name in ros} == ros, (
        "requirements-ros.txt pins differ from requirements.txt"
    )


def imports(package):
    """Top-level module names every .py file of the package (its launch file too) imports."""
    import ast

    names = set()
    for path in (ROOT / package).rglob("*.py"):
        if "build" in path.parts or path.name == "setup.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names |= {alias.name.split(".")[0] for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", PACKAGES)
def test_every_third_party_import_has_a_rosdep_key_or_a_pip_requirement(package):
    import sys

    manifest = parse_package(str(ROOT / package / "package.xml"))
    keys = {d.name for d in manifest.exec_depends + manifest.build_depends + manifest.test_depends}
    pip = requirements(ROOT / "requirements-ros.txt")
    stdlib = set(sys.stdlib_module_names)
    for name in sorted(imports(package) - stdlib - set(PACKAGES) - ROS_MODULES - {"pytest", "conftest"}):
        if name in ROSDEP:
            assert ROSDEP[name] in keys, f"{package} imports {name}: package.xml lacks {ROSDEP[name]}"
        elif name in PIP_ONLY:
            assert PIP_ONLY[name] in pip, (
                f"{package} imports {name}: requirements-ros.txt lacks {PIP_ONLY[name]}"
            )
        else:
            pytest.fail(f"{package} imports {name}: neither a known rosdep key nor in requirements-ros.txt")


def test_docs_give_the_colcon_steps_and_readme_no_longer_pips_requirements_txt_into_ros():
    docs = (ROOT / "docs" / "running.md").read_text()
    for step in (
        "rosdep install --from-paths src -y --ignore-src",
        "venv --system-site-packages",
        "pip install -r src/shipsim/requirements-ros.txt",
        "colcon build",
        "ros2 run bringup_scripts bringup",
    ):
        assert step in docs, step
    assert "pip install -r src/shipsim/requirements.txt" not in (ROOT / "README.md").read_text()
