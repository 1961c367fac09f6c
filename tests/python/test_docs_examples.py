"""The Python examples of README.md and docs/python.md, run as they are written, in a folder laid
out as they assume (kitti/, results/data, monolss.pth, 000005.png, front.yaml, drive.mp4, ...)
on the real files of ../shared. A block that raises fails the test; an example that the docs
change without the library, or the library without the docs, cannot go unnoticed."""
import os
import re
import subprocess

import numpy as np
import pytest

import monolss

SHARED = os.environ.get("MONOLSS_SHARED_DIR", "")
KITTI = os.path.join(SHARED, "kitti")
WEIGHTS = os.path.join(SHARED, "fixtures", "monolss_reference", "checkpoint_zip.pth")
MONOLSS = os.environ["MONOLSS_BINARY"]
SOURCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
needs_shared = pytest.mark.skipif(not os.path.isfile(WEIGHTS), reason="SKIPPED: the shared data directory is absent")
needs_docs = pytest.mark.skipif(not os.path.isfile(os.path.join(SOURCE, "README.md")),
                                reason="SKIPPED: run from outside the source tree (no README.md beside the tests)")

FRAMES = ["%06d" % i for i in range(6)]  # the frames of ../shared with images
VAL = ["000001", "000002", "000004", "000005"]  # those of them in KITTI's val split
FRONT_YAML = """%YAML:1.0
camera_matrix: !!opencv-matrix
  rows: 3
  cols: 3
  dt: d
  data: [721.5377, 0, 609.5593, 0, 721.5377, 172.854, 0, 0, 1]
image_width: 1242
image_height: 374
"""


def python_blocks(name):
    with open(os.path.join(SOURCE, name)) as f:
        return re.findall(r"```python\n(.*?)```", f.read(), flags=re.S)


def kitti_common_annos(folder, ids, with_score):
    """Annotations as kitti_common.get_label_annos gives them: l, h, w dimensions, an empty frame
    for a missing file."""
    annos = []
    for frame_id in ids:
        path = os.path.join(folder, frame_id + ".txt")
        rows = [line.split() for line in open(path)] if os.path.exists(path) else []
        rows = [r for r in rows if r]
        numbers = np.array([[float(v) for v in r[1:]] for r in rows]) if rows else np.zeros((0, 15))
        anno = {"name": np.array([r[0] for r in rows], dtype="U"), "truncated": numbers[:, 0],
                "occluded": numbers[:, 1], "alpha": numbers[:, 2], "bbox": numbers[:, 3:7],
                "dimensions": numbers[:, [9, 7, 8]], "location": numbers[:, 10:13], "rotation_y": numbers[:, 13]}
        if with_score:
            anno["score"] = numbers[:, 14] if numbers.shape[1] > 14 else np.ones(len(rows))
        annos.append(anno)
    return annos


@pytest.fixture(scope="module")
def sandbox(tmp_path_factory):
    """The folder the examples assume, and the names they use without defining them."""
    d = tmp_path_factory.mktemp("docs")
    for part in ("label_2", "calib", "image_2", "image_sizes.txt"):
        os.makedirs(d / "kitti" / "training", exist_ok=True)
        os.symlink(os.path.join(KITTI, "training", part), d / "kitti" / "training" / part)
    os.makedirs(d / "kitti" / "ImageSets")
    (d / "kitti" / "ImageSets" / "val.txt").write_text("\n".join(VAL) + "\n")
    os.makedirs(d / "results")
    os.symlink(os.path.join(KITTI, "predictions", "lidar_car_val", "data"), d / "results" / "data")
    os.symlink(WEIGHTS, d / "monolss.pth")
    os.symlink(os.path.join(KITTI, "training", "image_2", "000005.png"), d / "000005.png")
    os.symlink(os.path.join(KITTI, "training", "calib", "000005.txt"), d / "000005.txt")
    (d / "front.yaml").write_text(FRONT_YAML)

    def run(*args):
        subprocess.run([MONOLSS, *args], check=True, capture_output=True, cwd=d)

    # A drive of one's own: four rendered frames as a video (MPEG-4 wants an even height, hence 374
    # rows), and detect's output for it; `frame` is one of its frames.
    run("synth", "scenes", "--frames", "4", "--size", "1242x374", "--out", "drive_root", "--video", "drive.mp4")
    run("detect", "--weights", "monolss.pth", "--video", "drive.mp4", "--camera", "front.yaml", "--out", "video_out")
    gt_annos = kitti_common_annos(os.path.join(KITTI, "training", "label_2"), FRAMES, False)
    dt_annos = kitti_common_annos(os.path.join(KITTI, "predictions", "lidar_car_val", "data"), FRAMES, True)
    with open(d / "000005.txt") as f:
        p2 = next(np.array(line.split()[1:], dtype=float).reshape(3, 4) for line in f if line.startswith("P2:"))
    names = {"gt_annos": gt_annos, "dt_annos": dt_annos, "p2": p2, "frame": monolss.read_image(str(d / "drive_root" / "training" / "image_2" / "000000.png"))}
    return d, names


def run_blocks(name, sandbox, monkeypatch):
    d, names = sandbox
    monkeypatch.chdir(d)
    blocks = python_blocks(name)
    assert blocks, name + " has no Python examples"
    namespace = dict(names)
    for k, block in enumerate(blocks):
        try:
            exec(compile(block, "%s, Python block %d" % (name, k + 1), "exec"), namespace)
        except Exception as e:  # the block and its error, as a reader would meet them
            pytest.fail("%s, Python block %d raised %s: %s\n%s" % (name, k + 1, type(e).__name__, e, block))
    return namespace


@needs_shared
@needs_docs
def test_the_readme_example_runs(sandbox, monkeypatch):
    namespace = run_blocks("README.md", sandbox, monkeypatch)
    assert 0 <= namespace["r"].ap("Car", "3d", "moderate") <= 100


@needs_shared
@needs_docs
def test_every_example_of_the_python_guide_runs(sandbox, monkeypatch):
    namespace = run_blocks(os.path.join("docs", "python.md"), sandbox, monkeypatch)
    d, _ = sandbox
    assert sorted(os.listdir(d / "out")) and (d / "out_viz").is_dir() and (d / "refined").is_dir()
    assert namespace["result"]["location"].shape[1] == 3
