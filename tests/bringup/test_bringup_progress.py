"""`make demo`'s progress line: `[k/N] experiment: sim t / T s, x.x× real time, ETA` on a
terminal, nothing in a pipe; and the demo really drives it."""

import io

from bringup_scripts.progress import Progress, format_eta


class Terminal(io.StringIO):
    def isatty(self):
        return True


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_progress_line_on_a_terminal_with_rate_and_eta():
    out, clock = Terminal(), Clock()
    progress = Progress(2, 8, "irregular_pd", remaining_after=6 * 120.0, stream=out, clock=clock)
    progress(0.0, 120.0)
    clock.now += 10.0
    progress(30.0, 120.0)  # 3x real time: (90 + 720) / 3 = 270 s left
    text = out.getvalue()
    assert "\r[2/8] irregular_pd: sim 30.0 / 120.0 s, 3.0× real time, ETA 4 min 30 s" in text
    assert "\n" not in text  # rewritten in place
    clock.now += 30.0
    progress(120.0, 120.0)
    assert out.getvalue().endswith("\n")  # the finished line stays


def test_progress_is_rate_limited_and_quiet_in_a_pipe():
    out, clock = Terminal(), Clock()
    progress = Progress(1, 1, "x", stream=out, clock=clock)
    progress(0.0, 10.0)
    clock.now += 0.2
    progress(1.0, 10.0)
    assert out.getvalue().count("\r") == 1  # once a second at most
    pipe = io.StringIO()
    quiet = Progress(1, 1, "x", stream=pipe, clock=clock)
    for t in (0.0, 5.0, 10.0):
        clock.now += 2.0
        quiet(t, 10.0)
    assert pipe.getvalue() == ""


def test_eta_formats():
    assert [format_eta(s) for s in (5, 65, 3725, float("nan"))] == ["5 s", "1 min 05 s", "1 h 02 min", "?"]


def test_demo_gives_each_experiment_its_place_in_the_run(monkeypatch, tmp_path):
    from bringup_scripts import demo_command

    seen = []

    def fake_run(experiment, output, wall_timeout, progress=None):
        seen.append((progress.index, progress.count, progress.name, progress.remaining_after))
        raise SystemExit(0)

    monkeypatch.setattr(demo_command, "run_experiment", fake_run)
    try:
        demo_command.main(
            ["--output", str(tmp_path), "--only", "regular_pd", "irregular_pd", "--duration", "5"]
        )
    except SystemExit:
        pass
    assert seen == [(1, 2, "regular_pd", 5.0)]
