"""The paper's HTML report in headless Chromium (Debian's `chromium`, which .ci/run installs and
names in IWMSIM_CHROMIUM): opened offline from its folder, every image loads, the console shows
no error, and a screenshot at 1280 px width is not blank."""

import os
import subprocess

import numpy as np
import pytest
from PIL import Image

import iwmsim

CHROMIUM = os.environ.get("IWMSIM_CHROMIUM")

pytestmark = pytest.mark.skipif(not CHROMIUM, reason="IWMSIM_CHROMIUM is not set (.ci/run installs Chromium and sets it)")


def chromium(*args, cwd):
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files", "--enable-logging=stderr", "--v=0"]
    return subprocess.run([CHROMIUM, *flags, *args], cwd=cwd, capture_output=True, text=True, timeout=180)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("paper")
    iwmsim.paper(str(d / "p"), quick=True, seeds=1)
    return d / "p" / "index.html"


def test_every_image_loads_without_a_console_error(report):
    done = chromium("--virtual-time-budget=10000", "--dump-dom", report.as_uri(), cwd=report.parent)
    dom = done.stdout
    assert 'data-images="' in dom, done.stderr[-2000:]
    images = int(dom.split('data-images="')[1].split('"')[0])
    missing = int(dom.split('data-images-missing="')[1].split('"')[0])
    assert images >= 12 and missing == 0, (images, missing)
    # Chromium logs every console message of the page as INFO:CONSOLE; the report logs none, so
    # any such line is an error the page met (a failed script, an uncaught exception).
    console = [l for l in done.stderr.splitlines() if ":CONSOLE" in l]
    assert not console, console


def test_the_check_reports_a_missing_figure(report, tmp_path):
    # The same page with one figure moved away: the page's own check counts it and says so.
    page = tmp_path / "index.html"
    page.write_text(report.read_text().replace('src="figures/', 'src="' + report.parent.as_uri() + "/figures/").replace("fig11_sma.png", "absent.png"))
    dom = chromium("--virtual-time-budget=10000", "--dump-dom", page.as_uri(), cwd=tmp_path).stdout
    assert 'data-images-missing="1"' in dom and "absent.png" in dom


def test_a_screenshot_at_1280_px_is_not_blank(report, tmp_path):
    shot = tmp_path / "shot.png"
    done = chromium(f"--screenshot={shot}", "--window-size=1280,2400", "--hide-scrollbars", report.as_uri(), cwd=report.parent)
    assert shot.is_file(), done.stderr[-2000:]
    img = np.asarray(Image.open(shot).convert("RGB"))
    assert img.shape[1] == 1280
    ink = (img.min(axis=2) < 200).mean()
    colours = len(np.unique(img.reshape(-1, 3), axis=0))
    assert ink > 0.02 and colours > 100, (ink, colours)
