"""3-D pages in a notebook: an iframe while the notebook runs, a clear message when stored.

JupyterLab does not trust the stored outputs of a notebook it opens, so it strips an iframe
from stored HTML and keeps the text around it; outputs made in the session are trusted and
shown as written. The markup here puts the message inside the ``<iframe>`` element: a browser
never shows an iframe's content, and the sanitizer, which drops the tag, keeps its text. A
stored solution therefore says "run this cell", a live one plays the scene, and both keep the
same link, which JupyterLab resolves to the file under its own (base) URL.
"""

from __future__ import annotations

import dataclasses
import html
import os
import re
from pathlib import Path

from segdmp.data import Demonstration

__all__ = ["SCENE_FOLDER", "ScenePage", "show_page", "show_scene"]

SCENE_FOLDER = "build"
"""Folder, beside the notebook, that :func:`show_scene` writes pages into (git-ignored)."""

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


@dataclasses.dataclass(frozen=True)
class ScenePage:
    """A written page as a notebook shows it: ``src`` relative to the notebook's folder.

    Displaying it gives an iframe with a link to open the page in a tab; its text form names
    only the file, so a stored notebook stays small and compares equal on every run.
    """

    path: Path
    src: str
    width: int = 800
    height: int = 500

    def _repr_html_(self) -> str:
        url = html.escape(self.src, quote=True)
        name = html.escape(self.path.name)
        message = (
            f"Run this cell to see the 3-D scene here: the page ({name}) is written when the "
            "cell runs, and JupyterLab does not show a frame stored in a notebook."
        )
        return (
            f'<iframe src="{url}" width="{int(self.width)}" height="{int(self.height)}" '
            f'style="border: 1px solid #ccc">{html.escape(message)}</iframe>'
            f'<p><a href="{url}" target="_blank">open {name} in a new tab</a></p>'
        )

    def __repr__(self) -> str:
        return f"3-D scene {self.src}"


def show_page(path: str | os.PathLike, width: int = 800, height: int = 500) -> ScenePage:
    """Show a written page in a notebook: an iframe and a link, both relative to the notebook.

    The page is referenced by its path relative to the working directory (the notebook's
    folder, where JupyterLab and nbval start the kernel), never embedded.

    Raises
    ------
    FileNotFoundError
        When no page is at ``path``.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such page (write it with write_scene_page)")
    try:
        src = Path(os.path.relpath(path.resolve(), Path.cwd())).as_posix()
    except ValueError:  # another drive on Windows
        src = path.resolve().as_uri()
    return ScenePage(path=path, src=src, width=int(width), height=int(height))


def show_scene(
    demo: Demonstration, name: str, width: int = 800, height: int = 500, **page_options
) -> ScenePage:
    """Write a demonstration's 3-D page to ``build/<name>.html`` beside the notebook; show it.

    The page is :func:`segdmp.viz.write_scene_page`'s (``page_options`` are its keyword
    arguments, e.g. ``scene_urdfs``). Live, the notebook shows it in an iframe; a stored
    output says to run the cell, with a link that opens the page once the cell has run.

    Parameters
    ----------
    demo : Demonstration
        What to draw.
    name : str
        File name of the page in :data:`SCENE_FOLDER` (letters, digits, ``_``, ``-``, ``.``;
        ``.html`` is added when missing).
    width, height : int
        Size of the frame in the notebook, pixels.
    """
    from segdmp.viz._page import write_scene_page

    if not isinstance(name, str) or not _NAME.match(name) or ".." in name:
        raise ValueError(
            f"show_scene: name {name!r} must be a plain file name (letters, digits, _ - .), "
            f"written into {SCENE_FOLDER}/"
        )
    file_name = name if name.endswith(".html") else f"{name}.html"
    path = write_scene_page(demo, Path(SCENE_FOLDER) / file_name, **page_options)
    return show_page(path, width=width, height=height)
