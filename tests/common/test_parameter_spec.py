"""shipsim_common.parameter_spec: coercion, ranges, refusals with the parameter's name."""

import math

import pytest

from shipsim_common.parameter_spec import ParameterError, ParameterSpec, resolve

SPECS = [
    ParameterSpec("significant_height", 2.0, "Hs [m]", minimum=0.0, min_exclusive=True, maximum=30.0),
    ParameterSpec("n_components", 200, "number of components", minimum=1, maximum=100000),
    ParameterSpec("spectrum", "bretschneider", "spectrum", choices=("bretschneider", "jonswap")),
    ParameterSpec("mount_offset", [0.0, 0.0, 0.0], "offset [m]", length=3),
    ParameterSpec("loop", False, "repeat"),
]


def test_defaults_and_integer_for_float_accepted():
    values = resolve(SPECS, {"significant_height": 3})
    assert values["significant_height"] == 3.0 and isinstance(values["significant_height"], float)
    assert values["n_components"] == 200 and values["spectrum"] == "bretschneider"


@pytest.mark.parametrize(
    "name, value, words",
    [
        ("significant_height", 0.0, "(0, 30]"),
        ("significant_height", -1.0, "(0, 30]"),
        ("significant_height", math.nan, "outside"),
        ("significant_height", "high", "is not a number"),
        ("n_components", 0, "[1, 100000]"),
        ("n_components", 2.5, "integer"),
        ("spectrum", "pm", "one of 'bretschneider', 'jonswap'"),
        ("mount_offset", [1.0, 2.0], "needs 3"),
        ("loop", 1, "bool"),
    ],
)
def test_bad_values_name_the_parameter_and_range(name, value, words):
    with pytest.raises(ParameterError) as error:
        resolve(SPECS, {name: value})
    assert f"parameter '{name}'" in str(error.value)
    assert words in str(error.value)
    assert error.value.name == name


def test_unknown_parameter_refused_with_known_list():
    with pytest.raises(ParameterError, match="unknown; known parameters: loop, mount_offset"):
        resolve(SPECS, {"sea_stat": 5})
