"""report.html in a real headless browser: a screenshot of its first screen, and what it rendered.

Chromium (Debian's `chromium` package, or chromium-browser / google-chrome on the PATH)
is run headless, without a sandbox (it refuses to start as root with one) and on a
throw-away profile. `rendered(html)` returns the JSON the page's own script writes on
load (every image's natural size, every table's rows and box), read from the DOM the
browser dumps.
"""

import json
import os
import re
import shutil
import subprocess
import tempfile

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
SCREEN_PX = (1920, 1080)
TIMEOUT_S = 120.0


def find_browser():
    """The path of a Chromium-like browser on the PATH, or None."""
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def _run(browser, arguments, url):
    with tempfile.TemporaryDirectory(prefix="report-browser-") as profile:
        command = [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--mute-audio",
            "--no-first-run",
            "--disable-dev-shm-usage",
            f"--user-data-dir={profile}",
            f"--window-size={SCREEN_PX[0]},{SCREEN_PX[1]}",
            "--virtual-time-budget=10000",
            *arguments,
            url,
        ]
        return subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S, check=False)


def screenshot(html_path, png_path=None, browser=None):
    """Write a PNG of the first screen (SCREEN_PX) of `html_path`, next to it by default
    (report.png); return its path. RuntimeError when no browser is found or it fails."""
    browser = browser or find_browser()
    if browser is None:
        raise RuntimeError("no headless browser found (looked for " + ", ".join(BROWSERS) + ")")
    html_path = os.path.abspath(html_path)
    png_path = os.path.abspath(png_path or os.path.splitext(html_path)[0] + ".png")
    result = _run(browser, [f"--screenshot={png_path}"], "file://" + html_path)
    if result.returncode != 0 or not os.path.exists(png_path):
        raise RuntimeError(
            f"{browser} wrote no screenshot (status {result.returncode}): {result.stderr[-500:]}"
        )
    return png_path


def rendered(html_path, browser=None):
    """What the browser rendered of `html_path`: {'images': [...], 'tables': [...]}, from
    the page's render-check element after load."""
    browser = browser or find_browser()
    if browser is None:
        raise RuntimeError("no headless browser found (looked for " + ", ".join(BROWSERS) + ")")
    result = _run(browser, ["--dump-dom"], "file://" + os.path.abspath(html_path))
    match = re.search(r'<pre id="render-check" hidden="">(.*?)</pre>', result.stdout, re.S)
    if result.returncode != 0 or match is None or not match.group(1).strip():
        raise RuntimeError(
            f"{browser} rendered no check (status {result.returncode}): {result.stderr[-500:]}"
        )
    text = (
        match.group(1).replace("&quot;", '"').replace("&lt;", "<").replace("&gt;", ">").replace("&amp;", "&")
    )
    return json.loads(text)
