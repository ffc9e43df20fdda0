"""Record statistics against signals with known answers; the sea_stats command."""

import io
import math
import os

import numpy as np
import pytest

from ship_motion_pkg.record_statistics import (
    highest_third_height,
    peak_period,
    significant_amplitude,
    significant_height,
    zero_crossing_period,
)
from ship_motion_pkg.sea_statistics import generate_record, sea_statistics
from ship_motion_pkg.stats_command import RecordProgress, main

DT = 0.05


def test_statistics_of_a_sinusoid():
    t = np.arange(0.0, 600.0, DT)
    x = 1.5 * np.sin(2 * math.pi * t / 8.0 + 0.3)
    assert significant_height(x) == pytest.approx(4 * 1.5 / math.sqrt(2), rel=1e-3)
    assert significant_amplitude(x) == pytest.approx(2 * 1.5 / math.sqrt(2), rel=1e-3)
    assert highest_third_height(x) == pytest.approx(3.0, rel=1e-3)  # every wave is 2a high
    assert zero_crossing_period(x, DT) == pytest.approx(8.0, abs=DT / 10)
    # a single line: the Welch bin at 4 % resolution, so within half a bin
    assert peak_period(x, DT) == pytest.approx(8.0, rel=0.02)


def test_highest_third_of_a_narrow_band_gaussian_sea_is_four_sigma():
    # Rayleigh wave heights of a narrow-band Gaussian process: H1/3 = 4.00 σ (Longuet-Higgins
    # 1952). 400 components within ±2 % of 1 rad/s, 10 000 s: ~1600 waves, ~2.5 % scatter;
    # 25 samples a wave miss a crest by ≤ 1 − cos(π/25) < 1 %.
    rng = np.random.default_rng(0)
    omega = rng.uniform(0.98, 1.02, 400)
    t = np.arange(0.0, 10000.0, 0.25)
    x = np.cos(np.multiply.outer(t, omega) + rng.uniform(0, 2 * math.pi, 400)).sum(axis=1)
    assert highest_third_height(x) == pytest.approx(4.0 * np.std(x), rel=0.05)


@pytest.mark.slow
def test_records_meet_their_targets_for_a_short_crested_sea_at_speed():
    record = generate_record(
        {"sea_state": 6, "wave_heading": 2.2, "direction_count": 5, "ship_speed": 5.0, "seed": 2}, 7200.0
    )
    rows = {row.name: row for row in sea_statistics(record)}
    # Hs within the required 3 %, Tp 5 %; Tz of the record is a few % long because the
    # 0.25 % of energy cut above the range weighs in m2: 8 %.
    assert rows["Hs = 4 sqrt(m0)"].ratio == pytest.approx(1.0, abs=0.03)
    assert rows["Tp"].ratio == pytest.approx(1.0, abs=0.05)
    assert rows["Tz"].ratio == pytest.approx(1.0, abs=0.08)
    # Each DOF against 2√m0 of |H|²S integrated over the directions: the 2-hour record and the
    # discretisation (a resonant roll RAO sampled by ~10 components) agree to 5 %.
    for name in ("surge", "sway", "heave", "roll", "pitch", "yaw", "heave acceleration"):
        row = rows[f"significant {name}"]
        assert row.target > 0 and row.ratio == pytest.approx(1.0, abs=0.05), name


def test_command_prints_the_statistics_and_writes_the_pictures(tmp_path, capsys):
    scenario = tmp_path / "scenario.yaml"
    scenario.write_text(
        "/**:\n  ros__parameters:\n    gravity: 9.81\n    dt: 0.01\n"
        "sea_state:\n  ros__parameters:\n    sea_state: 4\n    component_count: 80\n"
    )
    status = main(
        [
            "--params-file",
            str(scenario),
            "-p",
            "wave_heading=1.9",
            "--duration",
            "1200",
            "--output",
            str(tmp_path / "pictures"),
            "--no-table2",
        ]
    )
    out = capsys.readouterr().out
    assert status == 0
    assert "sea_state 4" in out and "80 components" in out
    for quantity in ("Hs = 4 sqrt(m0)", "Tp", "Tz", "significant heave", "significant roll"):
        assert f"| {quantity} |" in out
    for name in ("spectrum.png", "raos.png", "motion.png"):
        data = (tmp_path / "pictures" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


@pytest.mark.slow
def test_command_prints_the_table_2_comparison(capsys):
    assert main(["-p", "sea_state=5", "--duration", "600"]) == 0
    out = capsys.readouterr().out
    assert "Table 2" in out
    assert "| coastal_patrol | 6 |" in out and "| aircraft_carrier | 4 |" in out


@pytest.mark.parametrize(
    "args, named",
    [
        (["-p", "sea_state=12"], "'sea_state'"),
        (["-p", "component_count=0"], "'component_count'"),
        (["-p", "motion_model=regular"], "irregular"),
        (["-p", "sea_state"], "NAME=VALUE"),
        (["--duration", "1"], "duration"),
    ],
)
def test_command_refuses_bad_input_with_one_line(capsys, args, named):
    assert main(args + ["--no-table2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0], err


def test_command_help(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    assert "--output" in out and "--params-file" in out and "Table 2" in out


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_long_record_reports_its_progress_and_has_the_same_bits_without_it():
    params = {"sea_state": 5, "seed": 3, "direction_count": 1}  # long-crested: 200 components
    fractions = []
    record = generate_record(params, 14400.0, progress=fractions.append)  # 4 h: five blocks per channel set
    assert len(fractions) > 8 and fractions[-1] == 1.0
    assert all(a < b for a, b in zip(fractions, fractions[1:]))
    plain = generate_record(params, 14400.0)
    for field in ("t", "motion", "acceleration", "fixed_point_elevation"):
        assert np.array_equal(getattr(record, field), getattr(plain, field))


def test_the_progress_line_is_rewritten_on_a_terminal_and_silent_in_a_pipe():
    ticks = iter(range(100))
    terminal = _Terminal()
    line = RecordProgress(3600.0, stream=terminal, period=0.5, clock=lambda: next(ticks))
    for fraction in (0.25, 0.5, 1.0):
        line(fraction)
    shown = terminal.getvalue().split("\r")[1:]
    assert shown[0].startswith("sea_stats: record 25 % of 3600 s, ETA 3 s")  # 1 s for a quarter
    assert shown[-1] == "sea_stats: record 100 % of 3600 s\033[K\n"
    piped = io.StringIO()
    quiet = RecordProgress(3600.0, stream=piped)
    for fraction in (0.25, 1.0):
        quiet(fraction)
    assert piped.getvalue() == ""


def test_the_command_shows_progress_on_a_terminal_only(tmp_path):
    import pty
    import subprocess
    import sys

    command = [
        sys.executable,
        "-m",
        "ship_motion_pkg.stats_command",
        "--duration",
        "14400",
        "--no-table2",
        "-p",
        "direction_count=1",
    ]
    leader, follower = pty.openpty()
    process = subprocess.Popen(command, stdin=follower, stdout=follower, stderr=follower, close_fds=True)
    os.close(follower)
    seen = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:  # the pty closes with the process
            break
        if not chunk:
            break
        seen += chunk
    assert process.wait(timeout=120) == 0
    os.close(leader)
    assert b"sea_stats: record 100 % of 14400 s" in seen
    piped = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert piped.returncode == 0 and "sea_stats: record" not in piped.stderr + piped.stdout
