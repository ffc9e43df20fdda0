"""The report as its reader gets it: summary against metrics.json, figures, ship-motion
units, the self-contained HTML (in headless Chromium where installed) and the verdicts.

Runs: short in-process runs (4 s) of the demo's two seas, regular and irregular, one
controller each plus a swap, analysed by `analyze` with --labels as a user would.
"""

import base64
import copy
import json
import re

import numpy as np
import pytest
from matplotlib.image import imread

from bringup_scripts.inprocess_runner import run_scenario
from bringup_scripts.scenario import load_scenario
from recording_pkg.analysis import browser
from recording_pkg.analysis.command import analyze
from recording_pkg.analysis.findings import findings
from recording_pkg.analysis.metrics import spectrum_with_band
from recording_pkg.analysis.report import DECK_SPECTRA_SIZE_PX, FIGURE_SIZE_PX, findings_table
from recording_pkg.analysis.sea_model import integral, run_sea_spectra, table1_spectra

DURATION = 4.0
RUNS = {  # label: (scenario, schedule)
    "regular_pd": ("sea_state_5_regular", [(0.0, "pd")]),
    "regular_rlc": ("sea_state_5_regular", [(0.0, "rlc")]),
    "irregular_pd": ("sea_state_5_irregular", [(0.0, "pd")]),
    "irregular_rlc": ("sea_state_5_irregular", [(0.0, "rlc")]),
    "swap": ("sea_state_5_irregular", [(0.0, "pd"), (2.0, "ship_ff")]),
    # The irregular pd run again, without the computation delay: the report pairs the two.
    "pd_no_delay": ("sea_state_5_irregular", [(0.0, "pd")], {"/**": {"command_delay_steps": 0}}),
}
# S1 the regular sea, S2 the irregular one (runs in that order); the swap has its own pair.
FIGURES = {
    "S1_horizontal.png": FIGURE_SIZE_PX,
    "S1_vertical.png": FIGURE_SIZE_PX,
    "S2_horizontal.png": FIGURE_SIZE_PX,
    "S2_vertical.png": FIGURE_SIZE_PX,
    "swap_horizontal.png": FIGURE_SIZE_PX,
    "swap_vertical.png": FIGURE_SIZE_PX,
    "fig1_wave_spectra.png": FIGURE_SIZE_PX,
    "S2_deck_spectra.png": DECK_SPECTRA_SIZE_PX,
}
TABLES = (
    "summary",
    "findings",
    "ship-motion",
    "deck-acceleration",
    "wave-elevation",
    "torque",
    "effort",
    "tip-error",
    "runs",
    "delay",
)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    paths = []
    for label, (scenario, schedule, *overrides) in RUNS.items():
        path = folder / f"{label}.mcap"
        controllers = sorted({name for _, name in schedule})
        if overrides:
            scenario = load_scenario(scenario)
            for section, values in overrides[0].items():
                scenario[section].update(values)
        run_scenario(scenario, DURATION, schedule=schedule, record=str(path), controllers=controllers)
        paths.append(str(path))
    out = folder / "out"
    analyze(paths, str(out), list(RUNS))
    return out


def markdown_table(text, header):
    """Rows (lists of cells) of the first Markdown table whose header starts with `header`."""
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith(f"| {header}"))
    rows = []
    for line in lines[start + 2 :]:
        if not line.startswith("|"):
            break
        rows.append([cell.strip() for cell in re.split(r"(?<!\\)\|", line)[1:-1]])
    return rows


def metrics_runs(out):
    return json.loads((out / "metrics.json").read_text())["runs"]


def test_the_summary_comes_first_and_its_numbers_are_metrics_json(report):
    text = (report / "report.md").read_text()
    assert text.index("## Summary") < text.index("## Tip response") < text.index("## Ship motion")
    rows = markdown_table(text, "experiment |")
    runs = metrics_runs(report)
    assert [row[0] for row in rows] == [run["label"] for run in runs] == list(RUNS)
    for row, run in zip(rows, runs):
        deck = run["tip_error"]["deck"]
        expected = [deck[d][f"{s}_in"] for d in ("horizontal", "vertical") for s in ("rms", "max")]
        assert [float(cell) for cell in row[4:8]] == pytest.approx(expected, rel=5e-3), row
        assert row[3] == "A"  # every run holds the same joint setpoint: one reference, worded once
    assert [row[1] for row in rows] == ["pd", "rlc", "pd", "rlc", "pd (0.0 s) → ship_ff (2.0 s)", "pd"]
    assert text.count("joint setpoint [0.0, 0.3, 0.2] rad") == 1


def test_every_figure_exists_is_drawn_and_has_its_size(report):
    folder = report / "figures"
    assert {p.name for p in folder.iterdir()} == set(FIGURES)
    text = (report / "report.md").read_text()
    assert set(re.findall(r"\]\(figures/([^)]+)\)", text)) == set(FIGURES)
    for name, (width, height) in FIGURES.items():
        pixels = imread(folder / name)
        assert pixels.shape[:2] == (height, width), name
        assert width >= 900
        assert pixels[..., :3].std() > 0.01, f"{name} is blank"


def test_ship_motion_has_a_row_per_sea_and_dof_with_angles_in_degrees(report):
    rows = markdown_table((report / "report.md").read_text(), "sea | DOF |")
    runs = metrics_runs(report)
    # Two seas, each once: the regular one (runs 0-1) and the irregular one (runs 2-4).
    assert [(row[0], row[1]) for row in rows] == [
        (s, dof) for s in ("S1", "S2") for dof in ("surge", "sway", "heave", "roll", "pitch", "yaw")
    ]
    for row in rows:
        run = runs[0] if row[0] == "S1" else runs[2]
        s = run["ship_motion"][row[1]]
        angle = row[1] in ("roll", "pitch", "yaw")
        assert row[2] == ("deg" if angle else "m")
        scale = 180 / np.pi if angle else 1.0
        assert float(row[4]) == pytest.approx(s["std"] * scale, rel=1e-3)
        assert float(row[3]) == pytest.approx(2 * s["std"] * scale, rel=1e-3)


def test_deck_acceleration_at_the_mount_in_metres_per_second_squared_and_g(report):
    rows = markdown_table((report / "report.md").read_text(), "sea | deck acceleration")
    runs = metrics_runs(report)
    components = ("vertical", "horizontal", "total")
    assert [(row[0], row[1]) for row in rows] == [(s, c) for s in ("S1", "S2") for c in components]
    for row in rows:
        a = (runs[0] if row[0] == "S1" else runs[2])["deck_acceleration"][row[1]]
        assert float(row[2]) == pytest.approx(a["rms_mps2"], rel=1e-3)
        assert float(row[4]) == pytest.approx(a["rms_mps2"] / 9.80665, rel=2e-3)
        assert float(row[5]) == pytest.approx(a["peak_mps2"] / 9.80665, rel=2e-3)


def test_the_html_holds_every_figure_and_nothing_outside(report):
    page = (report / "report.html").read_text()
    images = re.findall(
        r'<img alt="[^"]*" data-file="([^"]+)" width="(\d+)" height="(\d+)" '
        r'src="data:image/png;base64,([^"]+)">',
        page,
    )
    assert {name for name, *_ in images} == set(FIGURES)
    for name, width, height, data in images:
        assert base64.b64decode(data) == (report / "figures" / name).read_bytes()
        assert (int(width), int(height)) == FIGURES[name]
    assert 'src="http' not in page and "href=" not in page
    for table in TABLES:
        assert f'<table id="{table}">' in page


@pytest.mark.skipif(
    browser.find_browser() is None, reason="no Chromium on this machine (Debian: apt-get install chromium)"
)
def test_the_html_renders_in_headless_chromium_and_its_first_screen_is_saved(report):
    seen = browser.rendered(report / "report.html")
    assert sorted((i["alt"], i["width"], i["height"]) for i in seen["images"]) == sorted(
        (alt, *FIGURES[name])
        for alt, name in re.findall(
            r'<img alt="([^"]*)" data-file="([^"]+)"', (report / "report.html").read_text()
        )
    )
    assert all(image["complete"] for image in seen["images"])
    tables = {t["id"]: t for t in seen["tables"]}
    for name in TABLES:
        assert tables[name]["rows"] > 1 and tables[name]["height"] > 0 and tables[name]["width"] > 0, name
    shot = browser.screenshot(report / "report.html")
    assert shot == str(report / "report.png")
    pixels = imread(shot)
    assert pixels.shape[:2] == (browser.SCREEN_PX[1], browser.SCREEN_PX[0]) and pixels[..., :3].std() > 0.01


def _synthetic_metrics():
    """metrics.json entries of the four runs the findings use, numbers chosen to reproduce all three."""

    def run(label, model, controller, h, v, late=None):
        deck = {"horizontal": {"rms_in": h, "max_in": 1.5 * h}, "vertical": {"rms_in": v, "max_in": 1.5 * v}}
        if late is not None:
            deck["window_90_120"] = {"horizontal": {"rms_in": late[0]}, "vertical": {"rms_in": late[1]}}
        return {
            "label": label,
            "sea": {"motion_model": model},
            "controller_switches": [
                {"time_s": 0.0, "controller": "pd"},
                {"time_s": 0.0, "controller": controller},
            ],
            "tip_error": {"deck": deck},
        }

    return [
        run("regular_pd", "regular", "pd", 0.9, 0.85, (0.9, 0.85)),
        run("regular_rlc", "regular", "rlc", 0.2, 0.2, (0.001, 0.001)),
        run("irregular_pd", "irregular", "pd", 0.5, 0.46, (0.5, 0.5)),
        run("irregular_rlc", "irregular", "rlc", 0.5, 0.45, (0.45, 0.4)),
    ]


def _verdicts(path):
    return {f.key: f.reproduced for f in findings(json.loads(path.read_text())["runs"])}


def test_the_delay_table_pairs_the_runs_that_differ_in_delay_only(report):
    text = (report / "report.md").read_text()
    runs = {run["label"]: run for run in metrics_runs(report)}
    assert runs["irregular_pd"]["command_delay_steps"] == 1
    assert runs["pd_no_delay"]["command_delay_steps"] == 0
    [row] = markdown_table(text, "runs (delay 0 / 1) |")
    assert row[0] == "pd_no_delay / irregular_pd"
    for direction, cells in (("horizontal", row[2:5]), ("vertical", row[5:8])):
        without, with_delay = (
            runs[k]["tip_error"]["deck"][direction]["rms_in"] for k in ("pd_no_delay", "irregular_pd")
        )
        assert [float(c) for c in cells] == pytest.approx(
            [without, with_delay, with_delay / without], rel=5e-3
        )
        assert without != with_delay  # the delay changes the run
    # The findings take the run with the delay the controllers are designed for.
    assert findings(list(runs.values()))[2].ours.startswith("irregular_pd / irregular_rlc")


def test_the_verdicts_flip_when_a_runs_numbers_change(tmp_path):
    path = tmp_path / "metrics.json"
    runs = _synthetic_metrics()
    path.write_text(json.dumps({"runs": runs}))
    assert _verdicts(path) == {
        "pd_over_an_inch": True,
        "rlc_order_of_magnitude": True,
        "rlc_no_gain_irregular": True,
    }
    altered = copy.deepcopy(runs)
    altered[0]["tip_error"]["deck"]["vertical"]["max_in"] = 0.9  # PD under an inch
    altered[1]["tip_error"]["deck"]["window_90_120"]["horizontal"]["rms_in"] = 0.2  # RLC only 4.5x
    altered[3]["tip_error"]["deck"]["vertical"]["rms_in"] = 0.046  # RLC 10x in irregular waves
    path.write_text(json.dumps({"runs": altered}))
    assert _verdicts(path) == {
        "pd_over_an_inch": False,
        "rlc_order_of_magnitude": False,
        "rlc_no_gain_irregular": False,
    }
    found = findings(altered)
    assert [f.ratio for f in found] == pytest.approx([0.9, 4.5, 10.0])
    assert all(row[-1].startswith("not reproduced (ratio ") for row in findings_table(found).rows)
    # Without the runs a finding needs, it says so instead of a verdict.
    assert [f.reproduced for f in findings(altered[2:])] == [None, None, False]


def test_the_model_spectra_hold_their_significant_heights():
    omega = np.linspace(0.01, 12.0, 20000)
    for state in table1_spectra(omega, numbers=[3, 4, 5, 6]):
        height = 4 * np.sqrt(integral(state.density, omega))
        assert height == pytest.approx(state.significant_height_m, rel=2e-3)
    sea = run_sea_spectra(
        {
            "sea_state": -1,
            "significant_wave_height": 2.1336,
            "wave_period": 6.0,
            "vessel": "coastal_patrol",
            "wave_heading": 2.356194490192345,
        },
        omega,
    )
    assert sea.significant_height_m == pytest.approx(2.1336, rel=2e-3)
    assert all(np.all(density >= 0) for density in sea.dofs.values())
    assert integral(sea.dofs["heave"], omega) > 0
    assert run_sea_spectra({"motion_model": "regular"}, omega) is None


def test_the_welch_band_covers_a_known_spectrum_95_percent_of_the_time():
    # White noise of variance σ² sampled every dt: S(ω) = σ² dt / π per rad/s, one-sided.
    rng = np.random.default_rng(3)
    dt, sigma = 0.01, 0.7
    t = np.arange(24_000) * dt  # 240 s in 80 s segments: 5 of them, half overlapping
    _, _, low, high, nu = spectrum_with_band(t, sigma * rng.normal(size=len(t)), 80.0)
    truth = sigma**2 * dt / np.pi
    inside = (low[1:-1] <= truth) & (truth <= high[1:-1])
    assert nu == pytest.approx(9.57, abs=0.01)
    assert 0.93 <= inside.mean() <= 0.97
