"""ament_python package arm_dynamics_pkg.

Executables are launchers installed as data files into lib/arm_dynamics_pkg/, so a stock
`ros2 run arm_dynamics_pkg <exe>` finds them after colcon build and after a pip install alike
(a wheel ignores setup.cfg's install_scripts, so console_scripts would land in bin/).

The compiled RK4 step (src/moving_base_rk4.cpp, arm_dynamics_pkg.compiled_rk4) is an
optional extension: built where Pinocchio's and Eigen's headers and pybind11 are found
(the venv's cmeel prefix of the `pin` and `cmeel-eigen` wheels, or an ament/CMake prefix
such as /opt/ros/jazzy), skipped with a warning otherwise; the Python path then runs.
"""

import os
import shutil
import sysconfig

from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext

PACKAGE = "arm_dynamics_pkg"
EXECUTABLES = {
    "simulator": "arm_dynamics_pkg.simulator_node:main",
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


def _prefixes():
    """Where Pinocchio may be installed: the `pin` wheel's cmeel prefix, then ament/CMake prefixes."""
    paths = [os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix")]
    for variable in ("AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"):
        paths += [p for p in os.environ.get(variable, "").split(os.pathsep) if p]
    return paths + ["/usr/local", "/usr"]


def _found(candidates, relative):
    return next((c for c in candidates if os.path.exists(os.path.join(c, relative))), None)


def compiled_rk4_extension():
    """The Extension of the compiled RK4 step, or None (with a note) when its headers are missing."""
    try:
        import pybind11
    except ImportError:
        print("arm_dynamics_pkg: pybind11 not found; building without the compiled RK4 step")
        return None
    prefixes = _prefixes()
    pinocchio = _found([os.path.join(p, "include") for p in prefixes], "pinocchio/multibody.hpp")
    eigen = _found(
        [os.path.join(p, "include", sub) for p in prefixes for sub in ("eigen3", "")], "Eigen/Core"
    )
    if pinocchio is None or eigen is None:
        print(
            "arm_dynamics_pkg: Pinocchio 4 or Eigen headers not found; building without the compiled RK4 step"
        )
        return None
    library = os.path.join(os.path.dirname(pinocchio), "lib")
    return Extension(
        f"{PACKAGE}._moving_base_rk4",
        [os.path.join("src", "moving_base_rk4.cpp")],
        include_dirs=[pinocchio, eigen, pybind11.get_include()],
        library_dirs=[library],
        runtime_library_dirs=[library],
        libraries=["pinocchio_default", "boost_serialization"],
        # The definitions Pinocchio's CMake targets export (lib/cmake/pinocchio/pinocchioTargets.cmake):
        # its Boost.MPL variant sizes, and the explicit instantiations in libpinocchio_default.
        define_macros=[
            ("BOOST_MPL_LIMIT_LIST_SIZE", "30"),
            ("BOOST_MPL_LIMIT_VECTOR_SIZE", "30"),
            ("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None),
            ("BOOST_FUSION_INVOKE_MAX_ARITY", "12"),
            ("PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION", None),
        ],
        # No fused multiply-add: the same roundings as the Python path's arithmetic.
        extra_compile_args=["-std=c++17", "-O2", "-g0", "-ffp-contract=off", "-Wno-deprecated-declarations"],
        depends=[os.path.join("src", "moving_base_rk4.cpp"), os.path.join("src", "hydraulic_actuator.hpp")],
        optional=True,
        language="c++",
    )


class BuildExtensions(build_ext):
    """build_ext that reuses an up-to-date in-place build (`setup.py build_ext --inplace`,
    what `make` does for the source tree) instead of compiling Pinocchio's headers again:
    one newer than its sources, this file and the Pinocchio library it links."""

    def build_extension(self, ext):
        target = self.get_ext_fullpath(ext.name)
        here = os.path.dirname(os.path.abspath(__file__))
        inplace = os.path.join(here, *ext.name.split(".")) + sysconfig.get_config_var("EXT_SUFFIX")
        inputs = (
            ext.sources
            + list(ext.depends)
            + [os.path.join(here, "setup.py")]
            + [os.path.join(folder, f"lib{name}.so") for folder in ext.library_dirs for name in ext.libraries]
        )
        if (
            not self.inplace
            and os.path.exists(inplace)
            and all(
                os.path.getmtime(inplace) >= os.path.getmtime(path) for path in inputs if os.path.exists(path)
            )
        ):
            os.makedirs(os.path.dirname(target), exist_ok=True)
            shutil.copy2(inplace, target)
            return
        super().build_extension(ext)


EXTENSION = compiled_rk4_extension()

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
    ext_modules=[] if EXTENSION is None else [EXTENSION],
    cmdclass={"build_ext": BuildExtensions},
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="Shipboard manipulator simulator maintainers",
    maintainer_email="maintainers@shipsim.dev",
    description="Exact Pinocchio dynamics of a URDF arm on a moving deck; the simulator node.",
    license="MIT",
)
