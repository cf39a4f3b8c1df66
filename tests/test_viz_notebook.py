"""3-D pages in notebooks: show_scene writes beside the notebook; the markup survives storing."""

from __future__ import annotations

import html
import re

import numpy as np
import pytest

from segdmp.data import Demonstration
from segdmp.viz import SCENE_FOLDER, ScenePage, show_page, show_scene


def path_only_demo() -> Demonstration:
    """A 2 s straight TCP move without joints: the page draws the gripper and the path."""
    t = np.arange(250) / 125.0
    position = np.c_[0.4 + 0.1 * t / t[-1], np.zeros_like(t), np.full_like(t, 0.2)]
    quaternion = np.tile([0.0, 1.0, 0.0, 0.0], (t.size, 1))
    return Demonstration(t_s=t, position_m=position, quaternion_wxyz=quaternion)


def test_show_scene_writes_beside_the_notebook_and_links_relatively(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the kernel's working directory is the notebook's folder
    shown = show_scene(path_only_demo(), "welcome_scene")
    page = tmp_path / SCENE_FOLDER / "welcome_scene.html"
    assert page.is_file() and page.read_text().lstrip().lower().startswith("<!doctype html")
    assert isinstance(shown, ScenePage) and shown.src == "build/welcome_scene.html"
    markup = shown._repr_html_()
    frame = re.fullmatch(
        r'<iframe src="build/welcome_scene.html" width="800" height="500" [^>]*>([^<]+)</iframe>'
        r'<p><a href="build/welcome_scene.html" target="_blank">[^<]+</a></p>',
        markup,
    )
    assert frame, markup
    # The iframe's content is what a notebook shows when it strips the untrusted frame.
    assert "Run this cell to see the 3-D scene" in html.unescape(frame.group(1))
    # The text form (what nbval compares) names only the file.
    assert repr(shown) == "3-D scene build/welcome_scene.html"
    assert show_scene(path_only_demo(), "again.html", width=400).src == "build/again.html"


@pytest.mark.parametrize("name", ["../escape", "sub/page", "", ".hidden", 3])
def test_show_scene_refuses_a_name_that_is_not_a_plain_file_name(tmp_path, monkeypatch, name):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ValueError, match="must be a plain file name"):
        show_scene(path_only_demo(), name)
    assert not (tmp_path / SCENE_FOLDER).exists()


def test_show_page_needs_a_written_page(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileNotFoundError, match="no such page"):
        show_page(tmp_path / "missing.html")
    (tmp_path / "deep").mkdir()
    (tmp_path / "deep" / "p.html").write_text("<!doctype html><p>page</p>")
    assert show_page(tmp_path / "deep" / "p.html").src == "deep/p.html"
