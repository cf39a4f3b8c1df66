"""segdmp.data.Demonstration: validation, slicing, and an exact, pickle-free file round trip."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from segdmp.data import Demonstration, DemonstrationError, Phase


def make_demo(n: int = 50, seed: int = 0, **extra) -> Demonstration:
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 125.0
    quat = rng.normal(size=(n, 4))
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    fields = dict(
        t_s=t,
        position_m=rng.uniform(-0.5, 0.5, size=(n, 3)),
        quaternion_wxyz=quat,
        force_N=rng.normal(size=(n, 3)),
        torque_Nm=rng.normal(size=(n, 3)),
        linear_velocity_mps=rng.normal(size=(n, 3)),
        gripper_command=(t > t[n // 2]).astype(int),
        phase=np.full(n, int(Phase.INSERTION)),
        insertion_intervals=[[5, n - 5]],
        metadata={"task": "usb", "seed": seed},
    )
    fields.update(extra)
    return Demonstration(**fields)


def test_save_load_is_exact(tmp_path):
    demo = make_demo()
    path = demo.save(tmp_path / "demo.npz")
    loaded = Demonstration.load(path)
    assert loaded.equals(demo)
    assert loaded.metadata == {"task": "usb", "seed": 0}
    assert loaded.source == str(path)
    assert demo.to_bytes() == loaded.to_bytes()


@settings(deadline=None, max_examples=25)
@given(n=st.integers(2, 200), seed=st.integers(0, 2**32 - 1))
def test_round_trip_property(tmp_path_factory, n, seed):
    demo = make_demo(n=n, seed=seed, insertion_intervals=[[0, n]])
    path = demo.save(tmp_path_factory.mktemp("rt") / "d.npz")
    assert Demonstration.load(path).equals(demo)


def test_arrays_are_read_only():
    demo = make_demo()
    with pytest.raises(ValueError):
        demo.position_m[0, 0] = 1.0


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"t_s": np.r_[0.0, 0.1, 0.1, np.arange(3, 50) / 10]},
            "duplicate timestamps at samples 1 and 2",
        ),
        ({"t_s": np.r_[0.0, 0.2, 0.1, np.arange(3, 50) / 10]}, "unsorted timestamps"),
        ({"position_m": np.full((50, 3), np.nan)}, "'position_m' has NaN"),
        ({"position_m": np.zeros((50, 2))}, "'position_m' must have shape (50, 3)"),
        ({"position_m": np.full((50, 3), 250.0)}, "must be in metres"),
        ({"quaternion_wxyz": np.tile([1.0, 0.1, 0, 0], (50, 1))}, "not unit at sample 0"),
        ({"gripper_command": np.full(50, 2)}, "only 0 and 1"),
        ({"phase": np.full(50, 42)}, "codes outside"),
        ({"insertion_intervals": [[10, 5]]}, "0 <= start < end <= 50"),
        ({"force_N": np.zeros((49, 3))}, "'force_N' must have shape (50, 3)"),
        ({"metadata": {"x": object()}}, "not JSON-serialisable"),
    ],
)
def test_bad_input_is_named(change, message):
    with pytest.raises(DemonstrationError, match=None) as info:
        make_demo(**change)
    assert message in str(info.value)


def test_load_errors_name_the_file(tmp_path):
    missing = tmp_path / "nope.npz"
    with pytest.raises(DemonstrationError, match="nope.npz: no such demonstration file"):
        Demonstration.load(missing)
    broken = tmp_path / "broken.npz"
    broken.write_bytes(b"not a zip")
    with pytest.raises(DemonstrationError, match="broken.npz: not a readable .npz"):
        Demonstration.load(broken)
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, t_s=np.array([{"a": 1}], dtype=object))
    with pytest.raises(DemonstrationError, match="pickled objects"):
        Demonstration.load(pickled)
    no_pose = tmp_path / "no_pose.npz"
    np.savez(no_pose, t_s=np.arange(3.0))
    with pytest.raises(DemonstrationError, match="no_pose.npz: required field 'position_m'"):
        Demonstration.load(no_pose)


def test_unknown_field_and_version_are_refused(tmp_path):
    demo = make_demo()
    path = demo.save(tmp_path / "d.npz")
    with zipfile.ZipFile(path, "a") as archive, archive.open("extra.npy", "w") as handle:
        np.lib.format.write_array(handle, np.zeros(3))
    with pytest.raises(DemonstrationError, match=r"unknown fields \['extra'\]"):
        Demonstration.load(path)
    members = {k: v for k, v in np.load(demo.save(tmp_path / "e.npz")).items()}
    members["schema_version"] = np.asarray(99)
    with pytest.raises(DemonstrationError, match="schema_version 99"):
        Demonstration.from_arrays(members)


def test_slice_shifts_and_clips_intervals():
    demo = make_demo(n=50, insertion_intervals=[[10, 30]])
    part = demo.slice(20, 40)
    assert part.n_samples == 20
    np.testing.assert_array_equal(part.insertion_intervals, [[0, 10]])
    assert demo.slice(35, 50).insertion_intervals.shape == (0, 2)
    with pytest.raises(DemonstrationError, match="slice"):
        demo.slice(10, 11)


def test_signals_and_missing_fields():
    demo = make_demo()
    assert demo.cnn_signals().shape == (50, 9)
    assert demo.pose.shape == (50, 7)
    bare = Demonstration(demo.t_s, demo.position_m, demo.quaternion_wxyz, source="log.csv")
    with pytest.raises(DemonstrationError, match="log.csv: this demonstration has no force_N"):
        bare.cnn_signals()


def test_save_refuses_other_suffix_and_writes_atomically(tmp_path, monkeypatch):
    demo = make_demo()
    with pytest.raises(DemonstrationError, match="must end in .npz"):
        demo.save(tmp_path / "demo.csv")
    target = demo.save(tmp_path / "demo.npz")
    before = target.read_bytes()

    def explode(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("os.fsync", explode)
    with pytest.raises(KeyboardInterrupt):
        make_demo(seed=1).save(target)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["demo.npz"]
    assert json.loads(str(np.load(target)["metadata_json"]))["seed"] == 0


def _npz_with(members: dict[str, bytes]) -> bytes:
    import io
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return buffer.getvalue()


def _npy_header(shape: tuple[int, ...], descr: str = "<f8") -> bytes:
    import io

    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buffer, {"descr": descr, "fortran_order": False, "shape": shape}
    )
    return buffer.getvalue()


def test_a_member_too_large_is_refused_from_the_zip_header(tmp_path):
    import struct
    import tracemalloc

    path = tmp_path / "huge.npz"
    data = bytearray(_npz_with({"t_s.npy": _npy_header((3,)) + bytes(24)}))
    # the central directory says the member unpacks to 2 GB (as a zip bomb's would)
    k = data.index(b"PK\x01\x02")
    data[k + 24 : k + 28] = struct.pack("<I", 2**31)
    path.write_bytes(bytes(data))
    tracemalloc.start()
    with pytest.raises(DemonstrationError, match="unpacks to 2147483648 bytes.*refused"):
        Demonstration.load(path)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert peak < 50 * 2**20  # nothing near 2 GB was allocated


def test_an_array_header_larger_than_its_member_is_refused(tmp_path):
    path = tmp_path / "shape.npz"
    path.write_bytes(_npz_with({"t_s.npy": _npy_header((10**9,)) + bytes(64)}))
    with pytest.raises(DemonstrationError, match=r"claims shape \(1000000000,\)"):
        Demonstration.load(path)
    path.write_bytes(_npz_with({"t_s.npy": _npy_header((2,), "|O") + bytes(16)}))
    with pytest.raises(DemonstrationError, match="pickled objects"):
        Demonstration.load(path)
    path.write_bytes(_npz_with({f"m{k}.npy": b"" for k in range(100)}))
    with pytest.raises(DemonstrationError, match="100 members"):
        Demonstration.load(path)
