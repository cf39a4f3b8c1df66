"""JupyterLab in a real browser: the course as a student and an instructor open it.

The lab is started by ``make lab`` itself (its flags, its nbgrader settings) on a free port of
127.0.0.1, at the root URL and under a hub-style base URL, with a private settings directory
that turns autosave off, and driven by Playwright through Debian's chromium (no browser is
downloaded). Every notebook is run through the lab's own menus. Checked: opening a notebook
leaves it unmodified, and the file on disk is byte-identical afterwards; the student notebook
runs to the end with its exercises reporting NOT DONE and nothing else failing; an ipywidgets
slider renders and moving it redraws the plot; the solution's meshcat scene draws pixels in
its frame and its link loads; a stored scene reads "run this cell" instead of a dead frame;
no nbgrader menu, button or sidebar is shown.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import nbformat
import numpy as np
import pytest

from segdmp._course import exercise_cells
from segdmp.doctor import find_chromium

REPO_ROOT = Path(__file__).resolve().parent.parent
CHROMIUM = find_chromium()
STUDENT = "notebooks/02_dmp_basics.ipynb"
SOLUTION = "solutions/00_welcome.ipynb"
SCENE_CELL = 9  # 00's cell that writes and shows the welcome scene
STORED_DIR = "build/browser-test"  # git-ignored, removed afterwards

pytestmark = [
    pytest.mark.browser,
    pytest.mark.slow,
    pytest.mark.skipif(
        CHROMIUM is None,
        reason="needs Chromium (apt-get install chromium; .ci/run installs it)",
    ),
]


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@dataclass
class Lab:
    """A running ``make lab``: its URL parts and its log."""

    origin: str  # http://127.0.0.1:PORT
    base_url: str  # "/" or "/user/student/"
    token: str
    log: list[str]

    def url(self, path: str) -> str:
        # reset: a fresh workspace, not the notebooks an earlier test left open
        return f"{self.origin}{self.base_url}{path}?reset&token={self.token}"


def _settings(folder: Path) -> None:
    """User settings: no autosave, so only an explicit save could write a notebook; no news
    toast over the screenshots."""
    for plugin, values in (
        ("docmanager-extension/plugin", {"autosave": False}),
        ("apputils-extension/notification", {"fetchNews": "false"}),
    ):
        path = folder / "@jupyterlab" / f"{plugin}.jupyterlab-settings"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(values))


def _start_lab(base_url: str, home: Path) -> tuple[subprocess.Popen, Lab]:
    port = free_port()
    _settings(home / "settings")
    env = dict(
        os.environ,
        BROWSER="false",
        JUPYTERLAB_SETTINGS_DIR=str(home / "settings"),
        JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"),
        JUPYTER_RUNTIME_DIR=str(home / "runtime"),
        # a fresh data dir: no notebook was trusted (signed) on this machine before
        JUPYTER_DATA_DIR=str(home / "data"),
        JUPYTER_CONFIG_DIR=str(home / "config"),
    )
    process = subprocess.Popen(
        ["make", "--no-print-directory", "lab", f"LAB_PORT={port}", f"LAB_BASE_URL={base_url}"],
        cwd=REPO_ROOT,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    log: list[str] = []
    pattern = re.compile(rf"http://127\.0\.0\.1:{port}{re.escape(base_url)}lab\S*\?token=(\w+)")
    deadline = time.monotonic() + 180
    token = None
    while token is None and time.monotonic() < deadline:
        line = process.stdout.readline()
        if not line and process.poll() is not None:
            break
        log.append(line)
        match = pattern.search(line)
        token = match.group(1) if match else None
    if token is None:
        _stop(process)
        raise AssertionError("make lab printed no URL with a token:\n" + "".join(log[-30:]))
    threading.Thread(target=lambda: log.extend(process.stdout), daemon=True).start()
    return process, Lab(f"http://127.0.0.1:{port}", base_url, token, log)


def _stop(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGTERM)
        process.wait(timeout=30)
    except ProcessLookupError:
        pass
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=30)


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        # swiftshader: WebGL on the CPU, so meshcat draws without a GPU or a display
        chromium = playwright.chromium.launch(
            executable_path=CHROMIUM,
            args=["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"],
        )
        yield chromium
        chromium.close()


@pytest.fixture(scope="module", params=["/", "/user/student/"], ids=["root", "base-url"])
def lab(request, tmp_path_factory) -> Iterator[Lab]:
    process, running = _start_lab(request.param, tmp_path_factory.mktemp("lab"))
    try:
        yield running
    finally:
        _stop(process)


@pytest.fixture
def page(browser, lab):
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    tab = context.new_page()
    yield tab
    _shut_down_kernels(tab, lab)
    context.close()


def _shut_down_kernels(tab, lab: Lab) -> None:
    """Stop the kernels this test started, so the next test has the CPU."""
    headers = {"Authorization": f"token {lab.token}"}
    kernels = tab.request.get(f"{lab.origin}{lab.base_url}api/kernels", headers=headers).json()
    for kernel in kernels:
        tab.request.delete(f"{lab.origin}{lab.base_url}api/kernels/{kernel['id']}", headers=headers)


# -- driving the lab ---------------------------------------------------------------------------
# The notebook in front (other panels stay in the page, hidden).
PANEL = ".jp-NotebookPanel:not(.lm-mod-hidden)"
KERNEL_READY = """panel => {
    const name = document.querySelector(panel + ' .jp-KernelName');
    const status = document.querySelector(panel + ' .jp-Notebook-ExecutionIndicator');
    return name !== null && name.textContent.trim() === 'Python 3 (ipykernel)'
        && status !== null && status.dataset.status === 'idle';
}"""
# A prompt reads "[ ]:" before a run, "[*]:" while queued or running, "[7]:" once run.
RUN_STARTED = r"""panel => Array.from(
    document.querySelectorAll(panel + ' .jp-CodeCell .jp-InputPrompt')).some(
        p => /^\[(\*|\d+)\]:$/.test(p.textContent.trim()))"""
# Finished, or stopped at an error: the kernel idle and no cell queued any more.
RUN_OVER = r"""panel => {
    const prompts = Array.from(document.querySelectorAll(panel + ' .jp-CodeCell .jp-InputPrompt'))
        .map(p => p.textContent.trim());
    const status = document.querySelector(panel + ' .jp-Notebook-ExecutionIndicator');
    return status !== null && status.dataset.status === 'idle'
        && !prompts.includes('[*]:') && prompts.some(p => /^\[\d+\]:$/.test(p));
}"""


def open_notebook(tab, lab: Lab, path: str) -> None:
    """Open a notebook and wait until its kernel is connected and idle."""
    tab.goto(lab.url(f"lab/tree/{path}"))
    tab.wait_for_selector(f"{PANEL} .jp-Cell", timeout=120_000)
    tab.wait_for_function(KERNEL_READY, arg=PANEL, timeout=120_000)
    # The lab rewrites differing metadata as the kernel connects; give it the chance.
    tab.wait_for_timeout(2000)


def is_modified(tab) -> bool:
    return tab.evaluate("() => document.querySelector('.lm-TabBar-tab.jp-mod-dirty') !== null")


def menu(tab, top: str, item: str) -> None:
    """Click ``top`` in the menu bar, then ``item`` in its menu."""
    tab.locator(".lm-MenuBar-itemLabel", has_text=re.compile(rf"^{re.escape(top)}$")).click()
    tab.locator(".lm-Menu-itemLabel", has_text=re.compile(rf"^{re.escape(item)}$")).click()


def run_all_and_wait(tab, timeout_s: float = 240) -> None:
    """Clear the stored outputs, Run > Run All Cells, wait until the run is over; assert that
    every code cell ran (a run stops at the first error)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    # stored prompts would read as "already run"
    menu(tab, "Edit", "Clear Outputs of All Cells")
    for _attempt in range(3):  # a click may land while the menu bar is still settling
        menu(tab, "Run", "Run All Cells")
        try:
            tab.wait_for_function(RUN_STARTED, arg=PANEL, timeout=20_000, polling=200)
            break
        except PlaywrightTimeout:
            tab.keyboard.press("Escape")
    tab.wait_for_function(RUN_OVER, arg=PANEL, timeout=timeout_s * 1000, polling=1000)
    prompts = tab.locator(f"{PANEL} .jp-CodeCell .jp-InputPrompt").all_text_contents()
    not_run = [i for i, p in enumerate(prompts) if not re.fullmatch(r"\[\d+\]:", p.strip())]
    assert not not_run, f"code cells {not_run} did not run; errors: {error_outputs(tab)}"


def cell(tab, index: int):
    return tab.locator(f"{PANEL} .jp-Cell").nth(index)


def error_outputs(tab) -> list[str]:
    """Texts of outputs that report an exception (errors render as stderr with a traceback)."""
    stderr = "application/vnd.jupyter.stderr"
    texts = tab.locator(
        f"{PANEL} .jp-OutputArea-output[data-mime-type='{stderr}']"
    ).all_text_contents()
    return [t for t in texts if re.search(r"Traceback|Error\b|Exception\b", t)]


def assert_no_nbgrader_ui(tab) -> None:
    menus = tab.locator(".lm-MenuBar-itemLabel").all_text_contents()
    assert not [m for m in menus if "nbgrader" in m.lower()], f"nbgrader menu shown: {menus}"
    toolbar = tab.locator(f"{PANEL} .jp-Toolbar-item").all_text_contents()
    assert "Validate" not in [t.strip() for t in toolbar], "nbgrader's Validate button is shown"
    tabs = tab.evaluate(
        """() => Array.from(document.querySelectorAll('.lm-TabBar-tab')).map(t =>
            [t.getAttribute('title') || '', t.textContent, t.dataset.id || ''].join(' '))"""
    )
    assert not [t for t in tabs if "Create Assignment" in t or "nbgrader" in t.lower()], tabs


def png_rgb(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def screenshot_rgb(locator) -> np.ndarray:
    return png_rgb(locator.screenshot())


def object_fraction(image: np.ndarray) -> float:
    """Fraction of a meshcat frame's pixels that show an object: the arm's links and joints,
    the gripper and the path are darker than 150 in every channel, the background gradient and
    the bench lighter than 190. The top 30 rows hold meshcat's black "Open Controls" bar."""
    return float(np.mean(np.all(image[30:] < 150, axis=2)))


# -- the tests -----------------------------------------------------------------------------------
def test_student_notebook_runs_with_its_exercises_not_done_and_a_live_slider(page, lab):
    path = REPO_ROOT / STUDENT
    before = sha256(path)
    open_notebook(page, lab, STUDENT)
    assert not is_modified(page), "opening the notebook modified it (metadata the lab rewrites)"
    assert_no_nbgrader_ui(page)

    run_all_and_wait(page)
    assert error_outputs(page) == []
    solution = nbformat.read(REPO_ROOT / "solutions" / path.name, as_version=4)
    for exercise in exercise_cells(solution):
        text = cell(page, exercise.check_index).locator(".jp-OutputArea").text_content()
        assert "NOT DONE" in text, f"check cell {exercise.check_index} printed {text!r}"

    # The goal slider renders, and moving it redraws the plot below it.
    slider_cell = next(
        index
        for index, source in enumerate(c.source for c in solution.cells)
        if "ipywidgets.interact(" in source
    )
    interact = cell(page, slider_cell)
    slider = interact.locator(".widget-slider").first
    slider.scroll_into_view_if_needed()
    assert slider.is_visible() and slider.bounding_box()["width"] > 50
    plot = interact.locator(".jp-OutputArea-output img").first
    plot.wait_for(timeout=60_000)
    image_before, shot_before = plot.get_attribute("src"), screenshot_rgb(plot)
    readout = interact.locator(".widget-readout").first
    readout.click()
    page.keyboard.press("Control+a")
    page.keyboard.type("-8")
    page.keyboard.press("Enter")
    page.wait_for_function(
        """([panel, index, old]) => {
            const cells = document.querySelectorAll(panel + ' .jp-Cell');
            const img = cells[index].querySelector('.jp-OutputArea-output img');
            return img && img.getAttribute('src') !== old;
        }""",
        arg=[PANEL, slider_cell, image_before],
        timeout=60_000,
    )
    shot_after = screenshot_rgb(interact.locator(".jp-OutputArea-output img").first)
    if shot_after.shape == shot_before.shape:  # the new goal may resize the equal-aspect plot
        changed = float(np.mean(np.any(shot_before != shot_after, axis=2)))
        assert changed > 0.005, f"moving the slider changed {changed:.2%} of the plot's pixels"

    assert_no_nbgrader_ui(page)
    assert sha256(path) == before, f"{STUDENT} changed on disk"


def test_solution_plays_its_3d_scene_and_its_link_loads(page, lab):
    path = REPO_ROOT / SOLUTION
    before = sha256(path)
    open_notebook(page, lab, SOLUTION)
    assert not is_modified(page), "opening the notebook modified it (metadata the lab rewrites)"
    # Stored outputs of a notebook the lab has not seen run are untrusted: no frame.
    assert cell(page, SCENE_CELL).locator("iframe").count() == 0
    assert_no_nbgrader_ui(page)

    run_all_and_wait(page)
    assert error_outputs(page) == []

    frame = cell(page, SCENE_CELL).locator(".jp-OutputArea-output iframe")
    frame.scroll_into_view_if_needed()
    src = frame.get_attribute("src")
    assert src.startswith(f"{lab.origin}{lab.base_url}files/solutions/build/"), src
    canvas = page.frame_locator(f"{PANEL} .jp-OutputArea-output iframe").first.locator("canvas")
    canvas.wait_for(timeout=60_000)
    page.wait_for_timeout(3000)  # the viewer's first frames
    first = canvas.screenshot()
    page.wait_for_timeout(2000)
    later = canvas.screenshot()
    which = "root" if lab.base_url == "/" else "base-url"
    keep = Path(tempfile.gettempdir()) / f"segdmp-test-lab-scene-{which}.png"
    keep.write_bytes(first)  # for a look when the test fails
    # Measured (chromium 156, swiftshader): the arm, gripper and path cover 1.9 % of the frame
    # (the background and bench alone score 0) and 0.36 % of its pixels change in 2 s.
    drawn = object_fraction(png_rgb(first))
    assert drawn > 0.005, f"the meshcat frame shows no arm: {drawn:.2%} of its pixels ({keep})"
    moved = float(np.mean(np.any(np.abs(png_rgb(first) - png_rgb(later)) > 40, axis=2)))
    assert moved > 0.001, f"the scene does not play: {moved:.2%} of pixels changed in 2 s"

    link = cell(page, SCENE_CELL).locator(".jp-OutputArea-output a[href*='welcome_scene.html']")
    href = link.get_attribute("href")
    assert href.startswith(f"{lab.origin}{lab.base_url}files/"), href
    response = page.request.get(href)
    assert response.ok and "meshcat" in response.text().lower(), (response.status, href)

    assert sha256(path) == before, f"{SOLUTION} changed on disk"


@pytest.fixture
def stored_scene_notebook() -> Iterator[str]:
    """A notebook as a stored solution holds a scene: the cell's output kept, not yet run."""
    from segdmp.viz import ScenePage

    folder = REPO_ROOT / STORED_DIR
    folder.mkdir(parents=True, exist_ok=True)
    source = (
        "import numpy as np\n"
        "from segdmp.data import Demonstration\n"
        "from segdmp.viz import show_scene\n"
        "t = np.arange(250) / 125.0\n"
        "position = np.c_[0.4 + 0.05 * t, 0.1 * np.sin(t), 0.2 + 0.0 * t]\n"
        "quaternion = np.tile([0.0, 1.0, 0.0, 0.0], (t.size, 1))\n"
        "demo = Demonstration(t_s=t, position_m=position, quaternion_wxyz=quaternion)\n"
        'show_scene(demo, "stored")'
    )
    shown = ScenePage(path=Path("build/stored.html"), src="build/stored.html")
    code = nbformat.v4.new_code_cell(source, execution_count=1)
    code.outputs = [
        nbformat.v4.new_output(
            "execute_result",
            data={"text/html": shown._repr_html_(), "text/plain": repr(shown)},
            execution_count=1,
        )
    ]
    notebook = nbformat.v4.new_notebook(cells=[code])
    from segdmp._course import normalise_metadata

    normalise_metadata(notebook)
    nbformat.write(notebook, folder / "stored_scene.ipynb")
    try:
        yield f"{STORED_DIR}/stored_scene.ipynb"
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def test_a_stored_scene_asks_to_run_the_cell_and_plays_once_it_ran(
    page, lab, stored_scene_notebook
):
    open_notebook(page, lab, stored_scene_notebook)
    shown = cell(page, 0).locator(".jp-OutputArea-output[data-mime-type='text/html']")
    shown.scroll_into_view_if_needed()
    assert shown.locator("iframe").count() == 0
    assert "Run this cell to see the 3-D scene" in shown.inner_text()
    assert shown.locator("a", has_text="open stored.html in a new tab").count() == 1

    run_all_and_wait(page, timeout_s=120)
    assert error_outputs(page) == []
    shown = cell(page, 0).locator(".jp-OutputArea-output[data-mime-type='text/html']")
    shown.locator("iframe").wait_for(timeout=30_000)
    # what the reader sees: the frame, not the message inside the element
    assert "Run this cell" not in shown.inner_text()
    href = shown.locator("a").get_attribute("href")
    assert href.startswith(f"{lab.origin}{lab.base_url}files/{STORED_DIR}/build/stored.html")
    response = page.request.get(href)
    assert response.ok and "meshcat" in response.text().lower(), (response.status, href)
