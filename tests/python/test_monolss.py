"""The Python module against the monolss command on the real files of ../shared: evaluation
(from files and in memory), the kitti-object-eval-python drop-in, refinement, detection,
synthetic data, and bad input raising monolss.Error."""
import os
import subprocess

import numpy as np
import pytest

import monolss
from monolss.compat.kitti_object_eval_python import get_official_eval_result

SHARED = os.environ.get("MONOLSS_SHARED_DIR", "")
KITTI = os.path.join(SHARED, "kitti")
MONOLSS = os.environ["MONOLSS_BINARY"]
needs_shared = pytest.mark.skipif(not os.path.isdir(KITTI), reason="SKIPPED: the shared data directory is absent")
PREDICTIONS = {"lidar_car_val": "val", "monodle_val_dev": "val_dev"}


def run(*args):
    return subprocess.run([MONOLSS, *args], check=True, capture_output=True, text=True).stdout


def split_ids(name):
    with open(os.path.join(KITTI, "ImageSets", name + ".txt")) as f:
        return [line.strip() for line in f if line.strip()]


def read_annos(folder, ids, with_score, dimensions="hwl"):
    """Label or result files as annotation dicts (what kitti-object-eval-python's get_label_annos gives)."""
    annos = []
    for frame_id in ids:
        path = os.path.join(folder, frame_id + ".txt")
        rows = [r for r in (line.split() for line in open(path))] if os.path.exists(path) else []
        rows = [r for r in rows if r]
        numbers = np.array([[float(v) for v in r[1:]] for r in rows]) if rows else np.zeros((0, 15))
        hwl = numbers[:, 7:10]
        anno = {
            "name": np.array([r[0] for r in rows], dtype="U"),
            "truncated": numbers[:, 0],
            "occluded": numbers[:, 1],
            "alpha": numbers[:, 2],
            "bbox": numbers[:, 3:7],
            "dimensions": hwl if dimensions == "hwl" else hwl[:, [2, 0, 1]],
            "location": numbers[:, 10:13],
            "rotation_y": numbers[:, 13],
        }
        if with_score:
            anno["score"] = numbers[:, 14] if numbers.shape[1] > 14 else np.ones(len(rows))
        annos.append(anno)
    return annos


@needs_shared
@pytest.mark.parametrize("predictions", sorted(PREDICTIONS))
def test_evaluate_equals_the_command(predictions, tmp_path):
    det = os.path.join(KITTI, "predictions", predictions, "data")
    split = PREDICTIONS[predictions]
    table = run("eval", "--kitti-root", KITTI, "--split", split, "--det-dir", det, "--json", str(tmp_path / "r.json"))
    result = monolss.evaluate(os.path.join(KITTI, "training", "label_2"), det,
                              split=os.path.join(KITTI, "ImageSets", split + ".txt"))
    assert result.table() == table
    assert result.to_json().rstrip("\n") == (tmp_path / "r.json").read_text().rstrip("\n")
    assert result.ap("Car", "3d", "moderate") == result.as_dict()["results"]["Car"]["3d"]["R40"][1]
    assert result.curve("Car", "3d").shape == (3, 41)


@needs_shared
def test_evaluate_frames_from_arrays_equals_evaluate_from_files():
    ids = split_ids("val_dev")
    det = os.path.join(KITTI, "predictions", "monodle_val_dev", "data")
    gt = read_annos(os.path.join(KITTI, "training", "label_2"), ids, with_score=False)
    dt = read_annos(det, ids, with_score=True)
    from_files = monolss.evaluate(os.path.join(KITTI, "training", "label_2"), det, split=ids)
    in_memory = monolss.evaluate_frames(gt, dt, dimensions="hwl")
    assert in_memory.to_json() == from_files.to_json()


@needs_shared
def test_the_kitti_object_eval_python_drop_in_gives_the_devkits_numbers():
    ids = split_ids("val_dev")
    det = os.path.join(KITTI, "predictions", "monodle_val_dev", "data")
    gt = read_annos(os.path.join(KITTI, "training", "label_2"), ids, False, dimensions="lhw")
    dt = read_annos(det, ids, True, dimensions="lhw")
    details = {}
    result_str, ret_dict = get_official_eval_result(gt, dt, [0], PR_detail_dict=details)
    devkit = monolss.evaluate(os.path.join(KITTI, "training", "label_2"), det, split=ids, classes=["Car"])
    loose = monolss.evaluate(os.path.join(KITTI, "training", "label_2"), det, split=ids, classes=["Car"], overlaps="loose")
    for d in ("easy", "moderate", "hard"):
        assert ret_dict[f"Car_3d/{d}_R40"] == devkit.ap("Car", "3d", d)
        assert ret_dict[f"Car_bev/{d}_R40"] == devkit.ap("Car", "bev", d)
        assert ret_dict[f"Car_image/{d}_R40"] == devkit.ap("Car", "2d", d)
    assert f"3d   AP:{devkit.ap('Car', '3d', 'easy', points=11):.4f}, " in result_str  # R11 only in the text
    assert "Car AP@0.70, 0.70, 0.70:\nbbox AP:" in result_str
    assert "Car AP_R40@0.70, 0.50, 0.50:\n" in result_str
    assert f"3d   AP:{loose.ap('Car', '3d', 'easy'):.4f}, " in result_str
    assert details["3d"].shape == (1, 3, 2, 41)
    # Classes by name give the same.
    assert get_official_eval_result(gt, dt, "Car")[1] == ret_dict


@needs_shared
def test_the_drop_in_gives_zero_rows_for_a_class_without_detections():
    """OpenPCDet evaluates Car, Pedestrian and Cyclist by default; with Car-only predictions the
    original prints 0.0000 rows for the others, where the devkit evaluates nothing."""
    ids = split_ids("val")[:300]
    det = os.path.join(KITTI, "predictions", "lidar_car_val", "data")
    gt = read_annos(os.path.join(KITTI, "training", "label_2"), ids, False, dimensions="lhw")
    dt = read_annos(det, ids, True, dimensions="lhw")
    details = {}
    result_str, ret_dict = get_official_eval_result(gt, dt, ["Car", "Pedestrian", "Cyclist"], PR_detail_dict=details)
    assert "Pedestrian AP_R40@0.50, 0.50, 0.50:\nbbox AP:0.0000, 0.0000, 0.0000\n" in result_str
    assert ret_dict["Cyclist_3d/moderate_R40"] == 0 and ret_dict["Car_3d/moderate_R40"] > 0
    assert details["3d"].shape == (3, 3, 2, 41) and not details["3d"][1].any()


@needs_shared
def test_refine_dir_writes_what_the_command_writes(tmp_path):
    ids = split_ids("val_dev")[:150]
    split = tmp_path / "split.txt"
    split.write_text("\n".join(ids) + "\n")
    det = os.path.join(KITTI, "predictions", "monodle_val_dev", "data")
    run("refine", "--quiet", "--kitti-root", KITTI, "--split", str(split), "--det-dir", det, "--out", str(tmp_path / "cli"))
    refined, summary = monolss.Refiner().refine_dir(KITTI, str(split), det, out_dir=str(tmp_path / "py"))
    for frame_id in ids:
        for ext in (".txt", ".json"):
            assert (tmp_path / "py" / (frame_id + ext)).read_bytes() == (tmp_path / "cli" / (frame_id + ext)).read_bytes()
    assert len(refined) == len(ids) and summary["outcome"].shape == summary["depth_change"].shape
    # In memory, from the arrays the directory call returned, the refiner gives the same boxes again.
    frame = ids[0]
    with open(os.path.join(KITTI, "training", "calib", frame + ".txt")) as f:
        p2 = next(np.array(line.split()[1:], dtype=float).reshape(3, 4) for line in f if line.startswith("P2:"))
    with open(os.path.join(KITTI, "training", "image_sizes.txt")) as f:
        width, height = next((int(w), int(h)) for i, w, h in (line.split() for line in f) if i == frame)
    again, _ = monolss.Refiner().refine([{"id": frame, "P2": p2, "width": width, "height": height,
                                          "detections": read_annos(det, [frame], True)[0]}], dimensions="hwl")
    assert np.allclose(again[0]["location"], refined[frame]["location"], atol=1e-9)


def same_files(a, b, names):
    """Every named file is byte-identical in the folders a and b (and there are some)."""
    assert names
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


@needs_shared
def test_refine_dir_on_ones_own_frames_equals_the_command(tmp_path):
    """detect's output for one's own video, refined per 30-frame window by both doors: the pipeline
    decides the window, so Python cannot differ from the command (it refined whole recordings)."""
    det = tmp_path / "det"
    det.mkdir()
    ids = split_ids("val_dev")[:45]
    source = os.path.join(KITTI, "predictions", "monodle_val_dev", "data")
    for frame_id in ids:
        (det / (frame_id + ".txt")).write_bytes(open(os.path.join(source, frame_id + ".txt"), "rb").read())
    (det / "camera.txt").write_bytes(open(os.path.join(KITTI, "training", "calib", ids[0] + ".txt"), "rb").read())
    with open(os.path.join(KITTI, "training", "image_sizes.txt")) as f:
        sizes = {i: (w, h) for i, w, h in (line.split() for line in f if line.strip())}
    (det / "image_sizes.txt").write_text("".join(f"{i} {sizes[i][0]} {sizes[i][1]}\n" for i in ids))
    run("refine", "--quiet", "--det-dir", str(det), "--sequence", "--out", str(tmp_path / "cli"))
    refined, summary = monolss.Refiner(sequence=True).refine_dir(det_dir=str(det), out_dir=str(tmp_path / "py"))
    same_files(tmp_path / "cli", tmp_path / "py", [i + ext for i in ids for ext in (".txt", ".json")])
    assert summary["problem"].max() == 1  # two windows: 30 + 15 frames
    whole, _ = monolss.Refiner(sequence=True, window=0).refine_dir(det_dir=str(det))
    assert any(not np.array_equal(whole[i]["location"], refined[i]["location"]) for i in ids)


@needs_shared
def test_detect_files_writes_what_the_command_writes(tmp_path):
    weights = os.path.join(SHARED, "fixtures", "monolss_reference", "checkpoint_zip.pth")
    images = tmp_path / "images.txt"
    images.write_text("".join(os.path.join(KITTI, "training", "image_2", i + ".png") + "\n" for i in ("000001", "000004")))
    # On the AVX2 path (a narrower one than an AVX-512 CPU's own): the same files show the keyword is passed on.
    run("detect", "--weights", weights, "--images", str(images), "--intrinsics", "721.5377,721.5377,609.5593,172.854",
        "--threads", "2", "--winograd-isa", "avx2", "--out", str(tmp_path / "cli"))
    summary = monolss.detect_files(weights, str(tmp_path / "py"), images=str(images),
                                   intrinsics="721.5377,721.5377,609.5593,172.854", threads=2, winograd_isa="avx2")
    assert summary["frames"] == 2
    same_files(tmp_path / "cli", tmp_path / "py",
               ["000001.txt", "000001.json", "000004.txt", "000004.json", "camera.txt", "image_sizes.txt"])
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        monolss.detect_files(weights, str(tmp_path / "x"), images=str(images), colour=True)
    with pytest.raises(monolss.Error, match="^batch: expected 1..64"):
        monolss.detect_files(weights, str(tmp_path / "x"), images=str(images), intrinsics="700,700,600,180", batch=0)


@needs_shared
def test_detect_gives_what_the_command_writes(tmp_path):
    weights = os.path.join(SHARED, "fixtures", "monolss_reference", "checkpoint_zip.pth")
    detector = monolss.Detector(weights, threads=2)
    ids = ["000000", "000001", "000002", "000003", "000004", "000005"]
    for frame_id in ids:
        image_path = os.path.join(KITTI, "training", "image_2", frame_id + ".png")
        calib = os.path.join(KITTI, "training", "calib", frame_id + ".txt")
        run("detect", "--weights", weights, "--image", image_path, "--calib", calib, "--threads", "2",
            "--out", str(tmp_path / frame_id))
        expected = read_annos(str(tmp_path / frame_id), [frame_id], True)[0]
        got = detector.detect(monolss.read_image(image_path), calib)
        assert list(got["name"]) == list(expected["name"])
        for key in ("bbox", "dimensions", "location", "rotation_y", "alpha"):
            assert np.allclose(got[key], expected[key], atol=0.0051), key
        assert np.allclose(got["score"], expected["score"], atol=5.1e-5)
        if len(got["name"]):
            assert got["samples_depth"].shape == (len(got["name"]), 49)
    # RGB input with rgb=True is the same detection.
    image = monolss.read_image(os.path.join(KITTI, "training", "image_2", "000001.png"))
    calib = os.path.join(KITTI, "training", "calib", "000001.txt")
    assert np.array_equal(detector.detect(image[:, :, ::-1].copy(), calib, rgb=True)["bbox"],
                          detector.detect(image, calib)["bbox"])


@needs_shared
def test_detect_on_ones_own_camera(tmp_path):
    weights = os.path.join(SHARED, "fixtures", "monolss_reference", "checkpoint_zip.pth")
    detector = monolss.Detector(weights, threads=2, threshold=0.05)
    image_path = os.path.join(KITTI, "training", "image_2", "000001.png")
    image = monolss.read_image(image_path)
    # A camera of another focal length: seen through the virtual camera, as the command does.
    run("detect", "--weights", weights, "--image", image_path, "--intrinsics", "900,900,600,180", "--threads", "2",
        "--threshold", "0.05", "--out", str(tmp_path / "cli"))
    expected = read_annos(str(tmp_path / "cli"), ["000001"], True)[0]
    got = detector.detect(image, intrinsics=(900, 900, 600, 180))
    assert list(got["name"]) == list(expected["name"])
    assert len(got["name"]) > 0
    assert np.allclose(got["location"], expected["location"], atol=0.0051)
    assert np.allclose(got["bbox"], expected["bbox"], atol=0.0051)
    # The same camera as a (3,3) K and as a ROS camera YAML.
    K = np.array([[900, 0, 600], [0, 900, 180], [0, 0, 1]])
    assert np.array_equal(detector.detect(image, intrinsics=K)["location"], got["location"])
    yaml = tmp_path / "camera.yaml"
    yaml.write_text("camera_matrix:\n  rows: 3\n  cols: 3\n  data: [900, 0, 600, 0, 900, 180, 0, 0, 1]\n")
    assert np.array_equal(detector.detect(image, str(yaml))["location"], got["location"])
    # Lens distortion changes the input; off, the virtual camera changes it back.
    distorted = detector.detect(image, intrinsics=(900, 900, 600, 180), distortion=[-0.2, 0.05, 0, 0])
    assert distorted["location"].shape[1] == 3
    assert distorted["location"].shape != got["location"].shape or not np.array_equal(distorted["location"], got["location"])
    off = monolss.Detector(weights, threads=2, threshold=0.05, virtual_camera="off")
    assert not np.array_equal(off.detect(image, intrinsics=K)["location"], got["location"])
    with pytest.raises(monolss.Error, match="one of them"):
        detector.detect(image, os.path.join(KITTI, "training", "calib", "000001.txt"), intrinsics=K)
    with pytest.raises(monolss.Error, match="lies far outside"):
        detector.detect(image, intrinsics=(900, 900, 6000, 180))
    with pytest.raises(monolss.Error, match="virtual_camera"):
        monolss.Detector(weights, virtual_camera="sometimes")


def test_synthetic_scenes_and_predictions_evaluate(tmp_path):
    summary = monolss.synth.scenes(str(tmp_path / "root"), frames=8, size=(400, 160), seed=3)
    assert summary["frames"] == 8
    monolss.synth.predictions(str(tmp_path / "root"), "val", str(tmp_path / "pred"))
    result = monolss.evaluate(str(tmp_path / "root/training/label_2"), str(tmp_path / "pred"),
                              split=str(tmp_path / "root/ImageSets/val.txt"))
    assert result.num_frames == 2
    with pytest.raises(monolss.Error, match="did not write"):
        monolss.synth.scenes(str(tmp_path / "pred"), frames=2)


def one_frame(n=2):
    return {"name": np.array(["Car"] * n), "truncated": np.zeros(n), "occluded": np.zeros(n), "alpha": np.zeros(n),
            "bbox": np.tile([10.0, 20.0, 110.0, 80.0], (n, 1)), "dimensions": np.tile([1.5, 1.6, 3.9], (n, 1)),
            "location": np.tile([2.0, 1.7, 33.5], (n, 1)), "rotation_y": np.zeros(n), "score": np.ones(n)}


def test_bad_input_raises_monolss_error_with_the_field():
    assert issubclass(monolss.Error, ValueError)
    bad = one_frame()
    bad["bbox"] = np.zeros((2, 3))
    with pytest.raises(monolss.Error, match=r"dt\[0\]\['bbox'\]: expected shape \(2, 4\), got \(2, 3\)"):
        monolss.evaluate_frames([one_frame()], [bad], dimensions="hwl")
    nan = one_frame()
    nan["location"][1, 2] = np.nan
    with pytest.raises(monolss.Error, match=r"gt\[0\]\['location'\]: value 5 is not finite"):
        monolss.evaluate_frames([nan], [one_frame()], dimensions="hwl")
    with pytest.raises(monolss.Error, match="unknown evaluation class 'Bus'"):
        monolss.evaluate_frames([one_frame()], [one_frame()], dimensions="hwl", classes=["Bus"])
    no_score = one_frame()
    del no_score["score"]
    with pytest.raises(monolss.Error, match=r"dt\[0\]: missing field 'score'"):
        monolss.evaluate_frames([one_frame()], [no_score], dimensions="hwl")
    with pytest.raises(monolss.Error, match="same number of frames"):
        monolss.evaluate_frames([one_frame()], [], dimensions="hwl")
    with pytest.raises(monolss.Error, match="cannot open"):
        monolss.Detector("/nonexistent.pth")
    # In memory, depth_sigma is optional (the depth model's sigma then), and when given it is checked.
    frame = {"P2": np.array([[721.5, 0, 609.6, 44.9], [0, 721.5, 172.9, 0.2], [0, 0, 1, 0.003]]), "width": 1242,
             "height": 375, "detections": one_frame()}
    refined, summary = monolss.Refiner().refine([frame], dimensions="hwl")
    assert len(refined[0]["name"]) == len(one_frame()["name"]) and summary["text"].startswith("1 images, ")
    frame["detections"] = dict(one_frame(), depth_sigma=-np.ones(len(one_frame()["name"])) * 2)
    with pytest.raises(monolss.Error, match=r"\['depth_sigma'\]: value 0 must be positive"):
        monolss.Refiner().refine([frame], dimensions="hwl")
    with pytest.raises(monolss.Error, match="width and height must be 64..8192 pixels"):
        monolss.synth.scenes("/nonexistent/synth", frames=2, size=(0, 0))
    with pytest.raises(TypeError, match="unexpected keyword argument 'gravity'"):
        monolss.Refiner(gravity=1)
    import inspect
    assert list(inspect.signature(monolss.Refiner).parameters)[:3] == ["enable", "disable", "sigmas"]
    with pytest.raises(monolss.Error, match="threads: expected 0"):
        monolss.Refiner(threads=-5)
    with pytest.raises(monolss.Error, match="window goes with sequence"):
        monolss.Refiner(window=10)
    with pytest.raises(monolss.Error, match="threads: expected 0"):
        monolss.evaluate_frames([one_frame()], [one_frame()], dimensions="hwl", threads=-1)
    with pytest.raises(monolss.Error, match="focal lengths"):
        monolss.Refiner().refine([{"P2": np.zeros((3, 4)) + [[0, 0, 1, 0], [0, 0, 1, 0], [0, 0, 1, 0]],
                                   "width": 10, "height": 10, "detections": one_frame()}], dimensions="hwl")
    with pytest.raises(monolss.Error, match="is a file"):
        monolss.synth.scenes(__file__, frames=2)
    result = monolss.evaluate_frames([one_frame()], [one_frame()], dimensions="hwl")
    with pytest.raises(monolss.Error, match="difficulty"):
        result.ap("Car", "3d", "impossible")


def test_dimensions_have_no_default_and_columns_in_another_order_raise():
    with pytest.raises(TypeError, match="dimensions"):
        monolss.evaluate_frames([one_frame()], [one_frame()])
    with pytest.raises(TypeError, match="dimensions"):
        monolss.Refiner().refine([])
    # one_frame's Cars are h, w, l = 1.5, 1.6, 3.9: read as l, h, w they would be 1.5 m long and 3.9 m wide.
    with pytest.raises(monolss.Error, match=r"gt\[0\]: a Car's dimensions \(1.50, 1.60, 3.90\) reads as 1.60 m high, "
                                            r"3.90 m wide, 1.50 m long with dimensions='lhw', as 2 of the 2 Cars"):
        monolss.evaluate_frames([one_frame()], [one_frame()], dimensions="lhw")
    lhw = one_frame()
    lhw["dimensions"] = lhw["dimensions"][:, [2, 0, 1]]
    with pytest.raises(monolss.Error, match=r"dt\[1\]: a Car's dimensions \(3.90, 1.50, 1.60\) reads as 3.90 m high"):
        monolss.evaluate_frames([one_frame(), one_frame()], [one_frame(0), lhw], dimensions="hwl")
    # A poor detection among good ones is a detection, not a wrong order.
    odd = one_frame(3)
    odd["dimensions"][0] = [4.0, 1.6, 1.5]
    assert monolss.evaluate_frames([one_frame(3)], [odd], dimensions="hwl").num_detections == 3


def test_eval_results_pickle_and_show_their_numbers():
    import pickle
    result = monolss.evaluate_frames([one_frame(1)], [one_frame(1)], dimensions="hwl", classes=["Car", "Pedestrian"])
    again = pickle.loads(pickle.dumps(result))
    assert again.to_json() == result.to_json() and again.curve("Car", "3d").tolist() == result.curve("Car", "3d").tolist()
    car = " / ".join(f"{result.ap('Car', '3d', d):.2f}" for d in range(3))
    assert repr(result) == f"<EvalResult 1 frames, 1 detections: Car 3D R40 {car}, Pedestrian not evaluated (no detection)>"
    assert "file, line and field" in monolss.Error.__doc__


def test_missing_result_files_name_the_python_keyword(tmp_path):
    (tmp_path / "gt").mkdir(), (tmp_path / "det").mkdir()
    (tmp_path / "gt" / "000000.txt").write_text("Car 0.00 0 0.0 10 20 110 80 1.5 1.6 3.9 2.0 1.7 33.5 0.0\n")
    with pytest.raises(monolss.Error, match=r"1 result file\(s\) missing, ids: 000000 .*missing_as_empty=True in Python"):
        monolss.evaluate(str(tmp_path / "gt"), str(tmp_path / "det"))
    assert monolss.evaluate(str(tmp_path / "gt"), str(tmp_path / "det"), missing_as_empty=True).num_frames == 1


def test_aos_despite_invalid_alpha_takes_minus_ten_as_an_angle():
    dt = one_frame()
    dt["alpha"][1] = -10
    devkit = monolss.evaluate_frames([one_frame()], [dt], dimensions="hwl", classes=["Car"])
    assert not devkit.aos_computed and not devkit.evaluated("Car", "aos")
    python_rule = monolss.evaluate_frames([one_frame()], [dt], dimensions="hwl", classes=["Car"],
                                          aos_despite_invalid_alpha=True)
    assert python_rule.aos_computed and python_rule.evaluated("Car", "aos")
    assert 0 < python_rule.ap("Car", "aos", "easy") < python_rule.ap("Car", "2d", "easy")


@needs_shared
def test_detection_loads_no_libtorch():
    weights = os.path.join(SHARED, "fixtures", "monolss_reference", "checkpoint_zip.pth")
    monolss.Detector(weights, threads=1)
    with open("/proc/self/maps") as maps:
        assert "libtorch" not in maps.read()


def test_help_explains_every_argument():
    for argument in ("gt_dir", "det_dir", "split", "classes", "overlaps", "threads", "missing_as_empty"):
        assert argument in monolss.evaluate.__doc__
    assert "dimensions" in monolss.evaluate_frames.__doc__


@needs_shared
def test_submit_writes_the_commands_archive(tmp_path):
    """The submission pipeline through both doors: the same zip, byte for byte (the zip is
    deterministic), and two shards merged by Python give it again."""
    weights = os.path.join(SHARED, "fixtures", "monolss_reference", "checkpoint_zip.pth")
    root = tmp_path / "root"
    ids = ["000000", "000001", "000002", "000003", "000004", "000005"]
    for part in ("testing/image_2", "testing/calib", "ImageSets"):
        (root / part).mkdir(parents=True)
    for frame_id in ids:
        for folder, ext in (("image_2", ".png"), ("calib", ".txt")):
            (root / "testing" / folder / (frame_id + ext)).write_bytes(
                open(os.path.join(KITTI, "training", folder, frame_id + ext), "rb").read())
    (root / "ImageSets" / "test.txt").write_text("\n".join(ids) + "\n")
    run("submit", "--weights", weights, "--kitti-root", str(root), "--threads", "2", "--out", str(tmp_path / "cli.zip"))
    summary = monolss.submit(weights, str(root), str(tmp_path / "py.zip"), threads=2)
    assert summary["ids"] == 6 and summary["written"] == 6
    assert (tmp_path / "py.zip").read_bytes() == (tmp_path / "cli.zip").read_bytes()
    for shard in (0, 1):
        monolss.submit(weights, str(root), work_dir=str(tmp_path / f"part{shard}"), shard_index=shard, shard_count=2,
                       threads=2)
    merged = monolss.submit_merge([str(tmp_path / "part0"), str(tmp_path / "part1")], str(tmp_path / "merged.zip"),
                                  kitti_root=str(root))
    assert merged["recorded"] and (tmp_path / "merged.zip").read_bytes() == (tmp_path / "cli.zip").read_bytes()
    (tmp_path / "notes.zip").write_text("not an archive\n")
    with pytest.raises(monolss.Error, match="not an earlier output of this kind"):
        monolss.submit(weights, str(root), str(tmp_path / "notes.zip"))


def test_synthetic_scenes_equal_the_command(tmp_path):
    run("synth", "scenes", "--out", str(tmp_path / "cli"), "--frames", "3", "--seed", "4", "--size", "320x128")
    monolss.synth.scenes(str(tmp_path / "py"), frames=3, seed=4, size=(320, 128))
    names = sorted(str(p.relative_to(tmp_path / "cli")) for p in (tmp_path / "cli").rglob("*") if p.is_file())
    assert len(names) > 10
    same_files(tmp_path / "cli", tmp_path / "py", [n for n in names if n != ".monolss-set"])
