"""Any parameter value, any damaged scenario file, any damaged recording (hypothesis).

- parameters (every node's ParameterSpec table): a value is taken, or refused with one
  line naming the parameter; the simulator's and a controller's core then start or
  refuse the same way (what the node does at start, before any topic);
- scenario files (the bringup's plan): truncated, wrong types, unknown or duplicate
  keys: a plan, or one line (exit status 2 at the command line);
- recordings cut anywhere or with flipped bytes: the reader gives a clear RunFileError,
  or messages that are what was written (in order, none altered), never a hang.
"""

import math
import signal

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shipsim_common.errors import ConfigurationError
from shipsim_common.parameter_spec import ParameterError, resolve

from arm_dynamics_pkg import load_arm
from arm_dynamics_pkg.simulation import ArmSimulation
from arm_dynamics_pkg.simulator_parameters import SIMULATOR_PARAMETERS
from bringup_scripts.bringup_command import UsageError, build_parser, make_plan
from bringup_scripts.scenario import scenario_path
from controllers_pkg.controller_core import ControllerCore, controller_parameters
from recording_pkg.recorder.settings import RECORDER_PARAMETERS
from recording_pkg.run_file import rosbag2_layout
from recording_pkg.run_file.reader import RunFileError, iter_messages, open_run
from recording_pkg.run_file.writer import RunWriter
from ship_motion_pkg.sea_state_parameters import SEA_STATE_PARAMETERS

pytestmark = pytest.mark.slow

TABLES = {
    "sea_state": SEA_STATE_PARAMETERS,
    "simulator": SIMULATOR_PARAMETERS,
    "recorder": RECORDER_PARAMETERS,
    **{law: controller_parameters(law) for law in ("pd", "rlc", "adaptive_rlc", "ship_ff", "gravity_hold")},
}
values = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(2**63), 2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.lists(st.one_of(st.floats(allow_nan=True), st.integers(-5, 5), st.text(max_size=3)), max_size=6),
    st.sampled_from(["", "nan", "-1", "1e400", "pd", "rk4", "lockstep", "world", "joint", "0"]),
)


def one_line_naming(error, name):
    text = str(error)
    return "\n" not in text and name in text


def _specs(draw_table):
    return st.sampled_from(draw_table)


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(sorted(TABLES)).flatmap(
        lambda node: st.tuples(st.just(node), st.sampled_from(TABLES[node]))
    ),
    values,
)
def test_every_parameter_value_is_taken_or_refused_with_one_line_naming_it(node_spec, value):
    node, spec = node_spec
    try:
        resolved = resolve(TABLES[node], {spec.name: value})
    except ParameterError as error:
        assert one_line_naming(error, spec.name), str(error)
        return
    taken = resolved[spec.name]
    if isinstance(taken, float):
        assert not math.isnan(taken), f"{node}.{spec.name} took NaN from {value!r}"


_CORE_SPECS = [s for s in SIMULATOR_PARAMETERS if s.name not in ("urdf_file", "mode")] + [
    s for s in controller_parameters("pd") if s.name not in {t.name for t in SIMULATOR_PARAMETERS}
]


@settings(max_examples=30, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(_CORE_SPECS), values)
def test_the_cores_start_or_refuse_with_one_line_naming_the_parameter(spec, value):
    """What the simulator and a controller do at start with a parameter that passed its range."""
    in_simulator = spec in SIMULATOR_PARAMETERS
    table = SIMULATOR_PARAMETERS if in_simulator else controller_parameters("pd")
    try:
        params = resolve(table, {spec.name: value})
        if in_simulator:
            ArmSimulation(load_arm(params), params)
        else:
            ControllerCore("pd", params)
    except (ParameterError, ConfigurationError) as error:
        assert "\n" not in str(error) and "parameter" in str(error), str(error)


CALM = scenario_path("calm").read_text()
_LINES = CALM.splitlines(keepends=True)


def _mutated(kind, position, text):
    if kind == "truncate":
        return CALM[: position % len(CALM)]
    lines = list(_LINES)
    i = position % len(lines)
    if kind == "duplicate":
        # The line repeated: a key given twice in its mapping (or a comment, harmless).
        lines.insert(i, lines[i])
    elif kind == "unknown_key":
        lines.insert(i, f"    {text or 'x'}_extra: 1\n")
    elif kind == "wrong_type":
        key, colon, _ = lines[i].partition(":")
        if colon and key.strip() and not key.strip().startswith("#"):
            lines[i] = f"{key}: {text!r}\n"
    elif kind == "garbage":
        lines[i] = text + "\n"
    return "".join(lines)


@settings(max_examples=80, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.sampled_from(["truncate", "duplicate", "unknown_key", "wrong_type", "garbage"]),
    st.integers(0, 10**6),
    st.text(alphabet=st.characters(blacklist_categories=["Cs", "Cc"]), max_size=12),
)
def test_a_damaged_scenario_gives_a_plan_or_one_line(tmp_path_factory, kind, position, text):
    path = tmp_path_factory.mktemp("scenario") / "mine.yaml"
    path.write_text(_mutated(kind, position, text))
    try:
        make_plan(build_parser().parse_args([str(path)]))
    except UsageError as error:
        assert "\n" not in str(error) and str(path) in str(error), str(error)
        return
    # Taken: then it says what calm says, or a duplicate/garbage line was a comment or blank.
    if kind == "duplicate":
        line = _LINES[position % len(_LINES)]
        assert not line.strip() or line.strip().startswith("#") or ":" not in line, line


def test_a_duplicate_key_and_an_unknown_key_are_named(tmp_path):
    path = tmp_path / "dup.yaml"
    path.write_text(CALM.replace("    seed: 1\n", "    seed: 1\n    seed: 2\n"))
    with pytest.raises(UsageError, match="duplicate key 'seed'"):
        make_plan(build_parser().parse_args([str(path)]))
    path.write_text(CALM.replace("    seed: 1\n", "    seed: 1\n    sead_state: 3\n"))
    with pytest.raises(UsageError, match="sead_state.*did you mean sea_state"):
        make_plan(build_parser().parse_args([str(path)]))
    path.write_text(CALM.replace("lookahead: 1.0", "lookahead: soon"))
    with pytest.raises(UsageError, match="lookahead"):
        make_plan(build_parser().parse_args([str(path)]))


# --- recordings ---------------------------------------------------------------------------


def _counter_run(path):
    profile = rosbag2_layout.qos_profiles_yaml([rosbag2_layout.qos_profile()])
    written = []
    with RunWriter(path, chunk_size=40 * 60, compression="zstd") as writer:
        writer.add_topic("/a", "std_msgs/msg/UInt32", profile)
        writer.add_topic("/b", "std_msgs/msg/UInt32", profile)
        for k in range(400):
            topic = "/a" if k % 3 else "/b"
            data = b"\x00\x01\x00\x00" + k.to_bytes(4, "little")
            writer.write(topic, data, k * 1000)
            written.append((topic, k * 1000, data))
    return written


@pytest.fixture(scope="module")
def counter_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("run") / "counter.mcap"
    written = _counter_run(path)
    return path.read_bytes(), written


class _Hang(Exception):
    pass


def _read_all(path, seconds=20):
    def on_alarm(*_):
        raise _Hang(f"reading {path} took over {seconds} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(seconds)
    try:
        run = open_run(path)
        try:
            return [(c.topic, log, data) for c, log, _, data in iter_messages(run)], run.truncated
        finally:
            run.close()
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def _in_order_subset(read, written):
    position = {entry: i for i, entry in enumerate(written)}
    indexes = [position.get(entry, -1) for entry in read]
    return -1 not in indexes and indexes == sorted(indexes)


@settings(max_examples=60, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(
    st.one_of(st.none(), st.integers(0, 10**6)),
    st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), max_size=6),
)
def test_a_damaged_recording_reads_up_to_the_damage_or_fails_with_one_clear_error(
    counter_file, tmp_path_factory, cut, flips
):
    data, written = counter_file
    damaged = bytearray(data)
    for position, value in flips:
        damaged[position % len(damaged)] = value
    if cut is not None:
        damaged = damaged[: cut % (len(damaged) + 1)]
    path = tmp_path_factory.mktemp("damaged") / "run.mcap"
    path.write_bytes(bytes(damaged))
    try:
        read, truncated = _read_all(path)
    except RunFileError as error:
        assert "\n" not in str(error) and str(path) in str(error), str(error)
        return
    assert _in_order_subset(read, written), read[:5]
    if cut is None and not flips:
        assert len(read) == len(written) and truncated is None
    if cut is not None and not flips:
        assert read == written[: len(read)]  # a cut file: the messages before the cut
