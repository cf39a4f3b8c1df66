"""Everything but the network works where torch cannot be imported."""

from __future__ import annotations

import subprocess
import sys
import textwrap

# Run first in the child: any `import torch` (or torch.anything) raises ImportError.
_BLOCK_TORCH = """
import importlib.abc, sys
class _NoTorch(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "torch" or name.startswith("torch."):
            raise ImportError(f"{name} is made unimportable by the test")
sys.meta_path.insert(0, _NoTorch())
"""


def _run_without_torch(code: str) -> subprocess.CompletedProcess:
    script = _BLOCK_TORCH + textwrap.dedent(code)
    return subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=600
    )


def test_windows_detection_evaluation_and_baselines_need_no_torch():
    result = _run_without_torch(
        """
        import numpy as np
        import segdmp.cnn as cnn
        from segdmp.datasets import synthetic_teach
        from segdmp.experiments import make_detector

        demos = [synthetic_teach(t, seed=s) for s in range(2) for t in ("usb", "put-down")]
        starts = cnn.window_starts(demos[0].n_samples)
        labels, _ = cnn.window_labels(starts, demos[0].insertion_intervals)
        detection = cnn.detection_from_outputs(
            starts, np.full(len(starts), 0.99), np.tile([0.2, 0.4], (len(starts), 1)),
            demos[0].n_samples, cnn.WINDOW_SAMPLES,
        )
        threshold = make_detector("threshold")
        detectors = [
            cnn.fit_release_window(demos),
            cnn.fit_force_threshold(demos, damping_grid_Nspm=(0.0,), on_grid_N=(3.0, 8.0)),
            cnn.fit_window_features(demos, max_iter=5),
        ]
        scores = cnn.evaluate_detectors(detectors, demos)
        print(len(scores), len(threshold(demos[0])) >= 0, len(detection.segments))
        print(cnn.comparison_table(scores).splitlines()[0])
        print(cnn.DETECTION_THRESHOLD, cnn.MIN_WINDOWS, cnn.SIGNAL_NAMES[0])
        try:
            cnn.InsertionCNN
        except ImportError as err:
            print("network needs torch:", err)
        try:
            cnn.load_detector()
        except ImportError:
            print("weights need torch")
        print("torch" in sys.modules)
        """
    )
    assert result.returncode == 0, result.stderr[-3000:]
    lines = result.stdout.splitlines()
    assert lines[0] == "3 True 1"
    assert lines[1].startswith("detector")
    assert lines[2] == "0.95 3 Fx"
    assert lines[3].startswith("network needs torch")
    assert lines[4] == "weights need torch"
    assert lines[5] == "False"


def test_describe_split_needs_no_torch(tmp_path):
    import segdmp.datasets as ds

    for split in ("val",):
        ds.generate(
            "insertion-v1",
            split,
            n=3,
            out=tmp_path,
            teach=ds.synthetic_teach,
            generator="synthetic",
            progress=False,
        )
    result = _run_without_torch(
        f"""
        from segdmp.datasets import describe_split
        facts = describe_split({str(tmp_path / "val")!r})
        print(facts["windows"]["positive"] > 0)
        """
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip() == "True"


def test_importing_the_package_loads_neither_torch_nor_scikit_learn():
    code = (
        "import sys, segdmp.cnn, segdmp.io; "
        "print(','.join(m for m in ('torch', 'sklearn', 'pybullet') if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == ""
