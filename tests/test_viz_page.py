"""The animated meshcat page (segdmp.viz.write_scene_page), `segdmp render`, headless Chromium."""

from __future__ import annotations

import base64
import re
import shutil
import socket
import subprocess
import tempfile
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.cli import main as cli_main
from segdmp.data import Demonstration, DemonstrationError
from segdmp.doctor import find_chromium
from segdmp.quaternion import from_matrix
from segdmp.viz import (
    MAX_PAGE_BYTES,
    SceneObject,
    UrdfError,
    read_urdf,
    show_page,
    ur5_urdf_path,
    write_scene_page,
)
from segdmp.viz._page import _key_indices

RATE_HZ = 125.0
TCP_OFFSET_M = 0.1625  # segdmp.sim's TCP below the flange


def synthetic_demo(duration_s: float = 8.0, jitter_rad: float = 0.0, seed: int = 0):
    """A smooth joint-space move with a grasp in the middle; the TCP is the arm's FK."""
    t = np.arange(int(duration_s * RATE_HZ)) / RATE_HZ
    s = 0.5 - 0.5 * np.cos(np.pi * t / duration_s)
    q0 = np.array([0.0, -1.9, 1.9, -1.57, -1.57, 0.0])
    q1 = np.array([1.2, -1.3, 1.4, -1.67, -1.57, 0.8])
    q = q0 + s[:, None] * (q1 - q0) + 0.15 * np.sin(2 * np.pi * t / duration_s)[:, None]
    q = q + np.random.default_rng(seed).normal(0.0, jitter_rad, q.shape) if jitter_rad else q
    tcp = _tcp(q)
    command = ((t >= 0.3 * duration_s) & (t < 0.75 * duration_s)).astype(np.int8)
    width = np.where(command == 1, 0.02, 0.085)
    phase = np.select(
        [t < 0.3 * duration_s, t < 0.5 * duration_s, t < 0.75 * duration_s], [1, 3, 4], 5
    ).astype(np.int8)
    return Demonstration(
        t_s=t,
        position_m=tcp[:, :3, 3],
        quaternion_wxyz=from_matrix(tcp[:, :3, :3]),
        joint_positions_rad=q,
        gripper_command=command,
        gripper_width_m=width,
        phase=phase,
        source="synthetic",
    )


def _tcp(q):
    offset = np.eye(4)
    offset[2, 3] = TCP_OFFSET_M
    return read_urdf(ur5_urdf_path()).forward_kinematics(q)["tool0"] @ offset


def decode_page(page: str) -> list[dict]:
    """The meshcat commands embedded in a page (msgpack in base64 data: URLs)."""
    import umsgpack

    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)', page)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def tracks_of(commands: list[dict]) -> dict[str, dict[str, np.ndarray]]:
    """{node path: {"position"|"quaternion": (K, 1 + D) array of [frame, values...]}}."""
    out: dict[str, dict[str, np.ndarray]] = {}
    for command in commands:
        if command["type"] != "set_animation":
            continue
        for animation in command["animations"]:
            for track in animation["clip"]["tracks"]:
                keys = np.array([[k["time"], *k["value"]] for k in track["keys"]])
                out.setdefault(animation["path"], {})[track["name"].lstrip(".")] = keys
    return out


@pytest.fixture(scope="module")
def demo():
    return synthetic_demo()


@pytest.fixture(scope="module")
def page_commands(demo, tmp_path_factory):
    path = write_scene_page(demo, tmp_path_factory.mktemp("page") / "demo.html", fps=25.0)
    return path, decode_page(path.read_text())


def test_page_is_self_contained_small_and_atomic(tmp_path):
    long_demo = synthetic_demo(30.0)
    path = write_scene_page(long_demo, tmp_path / "demo.html")
    assert path == tmp_path / "demo.html"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demo.html"], "temporary file left"
    page = path.read_text()
    assert len(page.encode()) <= MAX_PAGE_BYTES
    assert "MeshCat.Viewer" in page, "the viewer script must be inlined"
    # Plays without network: no external scripts or styles, every fetch is a data: URL.
    assert not re.search(r"<script[^>]+src=", page)
    assert not re.search(r"<link[^>]+href=", page)
    fetched = re.findall(r'fetch\("([a-z]+):', page)
    assert fetched and set(fetched) == {"data"}


def test_joint_tracks_reproduce_the_joint_angles(demo, page_commands):
    _, commands = page_commands
    tracks = tracks_of(commands)
    model = read_urdf(ur5_urdf_path())
    fps = 25.0
    frames = np.arange(int(demo.duration_s * fps) + 1)
    samples = np.searchsorted(demo.t_s, frames / fps + 1e-9, side="right") - 1
    for k, name in enumerate(model.actuated_joints):
        joint = model.joint(name)
        (path,) = [p for p in tracks if p.endswith(f"/{name}/{joint.child}")]
        keys = tracks[path]["quaternion"]
        assert keys.shape[0] < frames.shape[0] / 3, "keys should be reduced on a smooth path"
        xyz, w = keys[:, 1:4], keys[:, 4]
        angle = np.unwrap(2 * np.arctan2(xyz @ joint.axis, w))
        shown = np.interp(frames, keys[:, 0], angle)
        error = np.angle(np.exp(1j * (shown - demo.joint_positions_rad[samples, k])))
        assert np.max(np.abs(error)) < 1.5e-3, f"{name}: off by {np.max(np.abs(error)):.4f} rad"


def test_fingers_follow_the_gripper_width(demo, page_commands):
    _, commands = page_commands
    tracks = tracks_of(commands)
    left = next(v for p, v in tracks.items() if p.endswith("gripper/finger_left"))["position"]
    right = next(v for p, v in tracks.items() if p.endswith("gripper/finger_right"))["position"]
    samples = np.rint(left[:, 0] / 25.0 * RATE_HZ).astype(int)
    pad_m = 0.010
    np.testing.assert_allclose(
        left[:, 1] - right[:, 1] - pad_m, demo.gripper_width_m[samples], atol=1e-6
    )
    assert {0.02, 0.085} <= set(np.round(left[:, 1] - right[:, 1] - pad_m, 4))


def _box_urdf(path: Path, size, rgba="0.8 0.6 0.4 1") -> Path:
    path.write_text(
        f"""<robot name="{path.stem}"><link name="body"><visual><origin xyz="0 0 {size[2] / 2}"/>
        <geometry><box size="{size[0]} {size[1]} {size[2]}"/></geometry>
        <material name="m"><color rgba="{rgba}"/></material></visual></link></robot>"""
    )
    return path


def test_graspable_peg_is_carried_only_while_the_gripper_holds_it(demo, tmp_path):
    tcp = _tcp(demo.joint_positions_rad)
    close = int(np.flatnonzero(demo.gripper_command)[0])
    release = int(np.flatnonzero(demo.gripper_command)[-1]) + 1
    peg_start = tcp[close, :3, 3] - [0.0, 0.0, 0.03]  # TCP 30 mm into a 60 mm peg
    peg = SceneObject(
        _box_urdf(tmp_path / "peg.urdf", (0.02, 0.02, 0.06)), tuple(peg_start), graspable=True
    )
    fixture = SceneObject(_box_urdf(tmp_path / "fixture.urdf", (0.2, 0.2, 0.02)), (0.4, 0.3, 0.0))
    far_peg = SceneObject(tmp_path / "peg.urdf", (-0.6, 0.0, 0.0), graspable=True)
    path = write_scene_page(demo, tmp_path / "grasp.html", scene_urdfs=[peg, fixture, far_peg])
    commands = decode_page(path.read_text())
    tracks = tracks_of(commands)
    assert not any("object_1" in p or "object_2" in p for p in tracks), "static objects moved"
    (peg_path,) = [p for p in tracks if p.endswith("object_0")]
    keys = tracks[peg_path]["position"]
    samples = np.rint(keys[:, 0] / 25.0 * RATE_HZ).astype(int)
    relative = np.linalg.inv(tcp[close]) @ np.r_[peg_start, 1.0]
    expected = np.array(
        [peg_start if k <= close else (tcp[min(k, release)] @ relative)[:3] for k in samples]
    )
    np.testing.assert_allclose(keys[:, 1:], expected, atol=2e-5)
    assert np.ptp(keys[:, 1:], axis=0).max() > 0.1, "the peg should travel with the gripper"
    boxes = [c for c in commands if c["type"] == "set_object" and "object_" in c["path"]]
    assert len(boxes) == 3 and all(
        c["object"]["geometries"][0]["type"] == "BoxGeometry" for c in boxes
    )


def test_scene_from_metadata_and_pose_only_demos(demo, tmp_path, monkeypatch):
    # metadata names URDFs inside the kit's assets/ folder: here a stand-in folder
    monkeypatch.setattr("segdmp.viz._page.assets_dir", lambda: tmp_path)
    _box_urdf(tmp_path / "block.urdf", (0.05, 0.05, 0.05))
    with_scene = demo.replace(
        metadata={"scene": [{"urdf": "block.urdf", "position_m": [0.3, 0, 0]}]}
    )
    commands = decode_page(write_scene_page(with_scene, tmp_path / "a.html").read_text())
    assert any(c["type"] == "set_object" and "object_0" in c["path"] for c in commands)
    pose_only = Demonstration(
        t_s=demo.t_s, position_m=demo.position_m, quaternion_wxyz=demo.quaternion_wxyz
    )
    with pytest.warns(UserWarning, match="without the arm"):
        path = write_scene_page(pose_only, tmp_path / "b.html")
    tracks = tracks_of(decode_page(path.read_text()))
    (tcp_path,) = [p for p in tracks if p.endswith("cell/tcp")]
    keys = tracks[tcp_path]["position"]
    samples = np.rint(keys[:, 0] / 25.0 * RATE_HZ).astype(int)
    np.testing.assert_allclose(keys[:, 1:], demo.position_m[samples], atol=1e-6)


@pytest.mark.parametrize("urdf", ["/etc/passwd", "../../../etc/passwd", "workpieces/../../x.urdf"])
def test_metadata_scene_outside_the_assets_is_refused(demo, tmp_path, urdf, capsys):
    evil = demo.replace(metadata={"scene": [{"urdf": urdf}]})
    with pytest.raises(DemonstrationError, match=r"metadata 'scene' urdf: .* is outside"):
        write_scene_page(evil, tmp_path / "evil.html")
    path = evil.save(tmp_path / "evil.npz")
    assert cli_main(["render", str(path), "--out", str(tmp_path / "evil.html")]) == 2
    assert "is outside" in capsys.readouterr().err
    assert not (tmp_path / "evil.html").exists()


def test_a_metadata_urdf_may_not_embed_meshes_from_outside(demo, tmp_path, monkeypatch):
    monkeypatch.setattr("segdmp.viz._page.assets_dir", lambda: tmp_path / "assets")
    (tmp_path / "assets").mkdir()
    secret = tmp_path / "secret.obj"
    secret.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    (tmp_path / "assets" / "sneaky.urdf").write_text(
        f'<robot name="s"><link name="a"><visual><geometry><mesh filename="{secret}"/>'
        "</geometry></visual></link></robot>"
    )
    sneaky = demo.replace(metadata={"scene": [{"urdf": "sneaky.urdf"}]})
    with pytest.raises(UrdfError, match="mesh: .*secret.obj.* is outside"):
        write_scene_page(sneaky, tmp_path / "sneaky.html")


def test_mismatched_tcp_is_reported(demo, tmp_path):
    shifted = demo.replace(
        position_m=demo.position_m + np.linspace(0, 0.05, demo.n_samples)[:, None]
    )
    with pytest.warns(UserWarning, match="not a fixed offset from the flange"):
        write_scene_page(shifted, tmp_path / "c.html")


def test_page_uses_only_reduced_meshes_and_opens_no_socket(demo, tmp_path, monkeypatch):
    import segdmp.viz._page as page_module

    def refuse(*args, **kwargs):
        raise AssertionError("must not happen while rendering")

    monkeypatch.setattr(page_module, "read_mesh_file", refuse)
    monkeypatch.setattr(socket.socket, "bind", refuse)
    monkeypatch.setattr(subprocess, "Popen", refuse)
    path = write_scene_page(demo, tmp_path / "d.html")
    meshes = [
        c
        for c in decode_page(path.read_text())
        if c["type"] == "set_object"
        and "/robot/" in c["path"]
        and c["object"]["geometries"][0]["type"] == "BufferGeometry"
    ]
    assert len(meshes) >= 7
    triangles = sum(
        len(c["object"]["geometries"][0]["data"]["index"]["array"].data) // 12 for c in meshes
    )
    assert 3000 < triangles <= 9000
    # A URDF naming the same meshes by absolute path (as segdmp.sim writes them) is matched
    # to the reduced meshes by the source files' SHA-256.
    tree = ET.parse(ur5_urdf_path())
    resolved = {v.uri: v.path for v in read_urdf(ur5_urdf_path()).visuals}
    for mesh in tree.getroot().iterfind("link/visual/geometry/mesh"):
        mesh.set("filename", str(resolved[mesh.get("filename")]))
    tree.write(tmp_path / "absolute.urdf")
    write_scene_page(demo, tmp_path / "e.html", robot_urdf=tmp_path / "absolute.urdf")


def test_size_limit_lowers_the_frame_rate_or_refuses(tmp_path):
    jittery = synthetic_demo(20.0, jitter_rad=0.01)
    full = write_scene_page(jittery, tmp_path / "full.html").stat().st_size
    with pytest.warns(UserWarning, match="trying 15.0 frames/s"):
        smaller = write_scene_page(jittery, tmp_path / "small.html", max_bytes=full - 30_000)
    assert smaller.stat().st_size <= full - 30_000
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(ValueError, match="even at 1 frame/s"):
            write_scene_page(jittery, tmp_path / "tiny.html", max_bytes=500_000)
    assert not (tmp_path / "tiny.html").exists()


def test_bad_arguments(demo, tmp_path):
    with pytest.raises(ValueError, match=r"must end in \.html"):
        write_scene_page(demo, tmp_path / "demo.png")
    with pytest.raises(ValueError, match="fps"):
        write_scene_page(demo, tmp_path / "demo.html", fps=0.0)
    with pytest.raises(ValueError, match="no link 'flange'"):
        write_scene_page(demo, tmp_path / "demo.html", flange_link="flange")
    rig = tmp_path / "rig.urdf"
    rig.write_text(
        '<robot name="r"><link name="a"/><link name="b"/><joint name="j" '
        'type="revolute"><parent link="a"/><child link="b"/></joint></robot>'
    )
    with pytest.raises(ValueError, match="1 columns"):
        write_scene_page(demo, tmp_path / "demo.html", robot_urdf=rig, flange_link="b")


def test_show_page_links_without_embedding(page_commands, monkeypatch):
    path, _ = page_commands
    monkeypatch.chdir(path.parent.parent)
    shown = show_page(path)
    markup = shown._repr_html_() if hasattr(shown, "_repr_html_") else shown.data
    assert f'src="{path.parent.name}/demo.html"' in markup
    assert len(markup) < 1000, "the page must be linked, not embedded"
    with pytest.raises(FileNotFoundError):
        show_page(path.parent / "missing.html")


def test_render_command(demo, tmp_path, capsys):
    npz = demo.save(tmp_path / "demo.npz")
    assert cli_main(["render", str(npz), "--out", str(tmp_path / "out.html")]) == 0
    assert "wrote" in capsys.readouterr().out
    assert (tmp_path / "out.html").stat().st_size <= MAX_PAGE_BYTES
    assert cli_main(["render", str(npz)]) == 0 and (tmp_path / "demo.html").is_file()
    assert cli_main(["render", str(npz)]) == 2  # an existing page is replaced only with --force
    assert "demo.html: exists; pass --force" in capsys.readouterr().err
    assert cli_main(["render", str(npz), "--out", str(tmp_path / "x.txt")]) == 2
    scene = ["--scene", str(tmp_path / "none.urdf"), "--force"]
    assert cli_main(["render", str(npz), *scene]) == 2
    (tmp_path / "broken.npz").write_bytes(b"not a zip")
    assert cli_main(["render", str(tmp_path / "broken.npz")]) == 2
    err = capsys.readouterr().err
    assert "no such URDF" in err and "not a readable .npz" in err


# -- headless Chromium ---------------------------------------------------------------------------
CHROMIUM = find_chromium()
# A pixel "differs" when some channel differs by more than this (0-255), which ignores
# antialiasing shades. Measured at 800 x 600 (chromium 156, swiftshader): one page shot twice
# at 700 ms differs in 0.3 % of pixels (virtual time is not exact, the arm moves a little);
# the arm page vs the bare page 3.2 %; the arm page at 0.7 s vs 3 s 3.3 %.
CHANNEL_THRESHOLD = 40


def _screenshot(page: Path, out: Path, virtual_time_ms: int) -> np.ndarray:
    from PIL import Image

    with tempfile.TemporaryDirectory() as profile:
        subprocess.run(
            [
                CHROMIUM,
                "--headless=new",
                "--no-sandbox",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--disable-gpu",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                f"--user-data-dir={profile}",
                "--window-size=800,600",
                f"--virtual-time-budget={virtual_time_ms}",
                f"--screenshot={out}",
                page.resolve().as_uri(),
            ],
            check=True,
            capture_output=True,
            timeout=120,
        )
    return np.asarray(Image.open(out).convert("RGB"), dtype=np.int16)


def _differing_fraction(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.mean(np.max(np.abs(a - b), axis=2) > CHANNEL_THRESHOLD))


def _ur5_without_visuals(folder: Path) -> Path:
    tree = ET.parse(ur5_urdf_path())
    for link in tree.getroot().findall("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    path = folder / "ur5_no_visuals.urdf"
    tree.write(path)
    return path


@pytest.mark.slow
@pytest.mark.browser
@pytest.mark.skipif(
    CHROMIUM is None,
    reason="needs Chromium (apt-get install chromium; .ci/run "
    "installs it); segdmp.cli._doctor.find_chromium() found none",
)
def test_headless_chromium_shows_the_arm_and_plays(demo, tmp_path):
    with_arm = write_scene_page(demo, tmp_path / "arm.html")
    # Same kinematics, hence the same camera, gripper and path, but nothing drawn for the links.
    bare = write_scene_page(demo, tmp_path / "bare.html", robot_urdf=_ur5_without_visuals(tmp_path))
    shot_arm = _screenshot(with_arm, tmp_path / "arm.png", 700)
    shot_bare = _screenshot(bare, tmp_path / "bare.png", 700)
    shot_later = _screenshot(with_arm, tmp_path / "later.png", 3000)
    keep = Path(tempfile.gettempdir()) / "segdmp-test-viz-arm.png"
    shutil.copyfile(tmp_path / "arm.png", keep)  # for a look when the test fails

    assert shot_arm.shape == (600, 800, 3)
    # Not a blank canvas: the bench, gripper and path are drawn in both pages.
    assert np.std(shot_bare) > 10
    # The arm's pixels (measured 3.2 %): a page whose meshes fail to draw would differ from the
    # bare page only by the run-to-run 0.3 %; 1.5 % sits between them with margin on both sides.
    arm_fraction = _differing_fraction(shot_arm, shot_bare)
    assert arm_fraction > 0.015, (
        f"the arm covers only {arm_fraction:.2%} of the screenshot ({keep})"
    )
    # The animation plays: 2.3 s later the arm has moved (measured 3.3 % of pixels changed; a
    # still page changes by the 0.3 % timing noise).
    moved_fraction = _differing_fraction(shot_arm, shot_later)
    assert moved_fraction > 0.015, f"only {moved_fraction:.2%} of pixels changed between times"


@settings(deadline=None, max_examples=40)
@given(
    seed=st.integers(0, 2**31),
    n=st.integers(2, 400),
    tolerance=st.floats(1e-4, 0.1),
    max_step=st.sampled_from([np.inf, 0.5]),
)
def test_key_reduction_keeps_linear_interpolation_within_tolerance(seed, n, tolerance, max_step):
    rng = np.random.default_rng(seed)
    values = np.cumsum(rng.normal(0.0, 0.02, (n, 2)), axis=0) * rng.uniform(0, 3)
    keys = _key_indices(values, tolerance, max_step=max_step)
    assert keys[0] == 0 and keys[-1] == n - 1 and np.all(np.diff(keys) > 0)
    frames = np.arange(n)
    for column in range(2):
        shown = np.interp(frames, keys, values[keys, column])
        assert np.max(np.abs(shown - values[:, column])) <= tolerance + 1e-12
    # keys further apart than one frame differ by at most max_step (adjacent ones cannot split)
    spread = np.abs(np.diff(values[keys], axis=0)).max(axis=1)
    assert np.all(spread[np.diff(keys) > 1] <= max_step + 1e-12)


def test_page_has_a_title_legend_and_caption(tmp_path):
    from segdmp.data import Phase

    demo = synthetic_demo()
    phase = np.full(demo.n_samples, int(Phase.INITIAL_APPROACH), dtype=np.int8)
    phase[demo.n_samples // 2 :] = int(Phase.INSERTION)
    labelled = demo.replace(phase=phase)
    page = write_scene_page(
        labelled, tmp_path / "p.html", title="An <execution>", caption="what & why"
    ).read_text()
    overlay = page[page.index('<div id="segdmp-overlay"') :]
    assert "An &lt;execution&gt;" in overlay and "what &amp; why" in overlay  # escaped
    legend = re.search(r'<ul id="segdmp-legend"[^>]*>(.*?)</ul>', overlay).group(1)
    assert re.findall(r"</span>([^<]+)</li>", legend) == ["initial approach", "insertion"]
    assert overlay.index("</div>") < overlay.index("</body>")
    unlabelled = write_scene_page(demo.replace(phase=None), tmp_path / "q.html").read_text()
    assert "TCP path</li>" in unlabelled and 'id="segdmp-caption"' not in unlabelled
