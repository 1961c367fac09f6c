"""The typed, self-describing API: stubs and py.typed beside the module, `mypy --strict` on a client,
inspect.signature on every public function, TypeErrors that name the argument, reprs with content."""
import inspect
import os
import pathlib
import pickle
import re
import subprocess
import sys

import pytest

import monolss

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE = os.path.dirname(os.path.abspath(monolss.__file__))


def mypy(script):
    """mypy --strict on a script, finding monolss as its user would: installed (py.typed), or in the
    build tree through MYPYPATH."""
    env = dict(os.environ)
    parent = os.path.dirname(PACKAGE)
    if os.path.basename(parent) not in ("site-packages", "dist-packages"):
        env["MYPYPATH"] = parent
    return subprocess.run(
        [sys.executable, "-m", "mypy", "--strict", "--follow-imports=silent", "--no-incremental",
         "--python-executable", sys.executable, os.path.join(HERE, "typing", script)],
        capture_output=True, text=True, env=env, cwd=HERE)


def test_the_stubs_and_py_typed_ship_beside_the_module():
    assert os.path.isfile(os.path.join(PACKAGE, "py.typed"))
    stub = pathlib.Path(PACKAGE, "_monolss", "__init__.pyi").read_text()
    assert pathlib.Path(PACKAGE, "_monolss", "synth.pyi").is_file()
    for name in ("def evaluate(", "def evaluate_frames(", "def detect_files(", "def submit(", "def submit_merge(",
                 "def read_image(", "class Detector:", "class EvalResult:", "class Refiner:", "class Error(ValueError):"):
        assert name in stub, name
    assert "*args" not in stub and "**kwargs" not in stub
    assert "def evaluate_frames(gt: Sequence[Any], dt: Sequence[Any], *, dimensions: str," in stub


def test_mypy_strict_passes_on_a_client():
    run = mypy("client.py")
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Success" in run.stdout


def test_mypy_strict_reports_each_wrong_call():
    marked = [i + 1 for i, line in enumerate(pathlib.Path(HERE, "typing", "mistakes.py").read_text().splitlines())
              if "# error" in line]
    run = mypy("mistakes.py")
    reported = sorted({int(m) for m in re.findall(r"mistakes\.py:(\d+): error", run.stdout)})
    assert reported == marked, run.stdout + run.stderr


def test_every_public_function_and_class_has_a_signature():
    for name in ("evaluate", "evaluate_frames", "detect_files", "submit", "submit_merge", "read_image"):
        assert inspect.signature(getattr(monolss, name)).parameters, name
    for function in (monolss.synth.scenes, monolss.synth.predictions):
        assert "out" in inspect.signature(function).parameters
    assert list(inspect.signature(monolss.Refiner).parameters)[:3] == ["enable", "disable", "sigmas"]
    assert all(p.kind == p.KEYWORD_ONLY for p in inspect.signature(monolss.Refiner).parameters.values())
    assert list(inspect.signature(monolss.Detector).parameters)[0] == "weights"
    assert "cls" in inspect.signature(monolss.EvalResult.ap).parameters
    detect_files = inspect.signature(monolss.detect_files).parameters
    assert detect_files["batch"].kind == inspect.Parameter.KEYWORD_ONLY and str(detect_files["batch"].default) == "1"
    assert "dimensions: str" in str(inspect.signature(monolss.evaluate_frames))
    for cls in (monolss.Detector, monolss.EvalResult, monolss.Refiner, monolss.Error):
        assert cls.__doc__ and len(cls.__doc__) > 30, cls


def test_wrong_types_raise_a_type_error_that_names_the_argument():
    cases = [
        (lambda: monolss.evaluate("gt", "dt", classes="Car"), r"^evaluate\(\): classes must be a list of str, not str \('Car'\)$"),
        (lambda: monolss.evaluate_frames([], [], dimensions=3), r"dimensions must be a str, not int"),
        (lambda: monolss.Refiner(threads="2"), r"^Refiner\(\): threads must be an int, not str"),
        (lambda: monolss.Refiner(sigma={"ground": 1}), r"^Refiner\(\): got an unexpected keyword argument 'sigma'$"),
        (lambda: monolss.synth.scenes("x", size=(640, "192")), r"^synth\.scenes\(\): size must be"),
        (lambda: monolss.detect_files("w.pth", "out", images="x", overwrite="yes"), r"overwrite must be True or False"),
        (lambda: monolss.evaluate_frames([], []), r"missing a required argument: 'dimensions'"),
    ]
    for call, message in cases:
        with pytest.raises(TypeError, match=message):
            call()
        try:
            call()
        except TypeError as e:
            assert "incompatible function arguments" not in str(e)


def test_option_errors_name_the_python_keyword_not_the_commands_option(tmp_path):
    with pytest.raises(monolss.Error, match=r"^window goes with sequence"):
        monolss.Refiner(window=10)
    with pytest.raises(monolss.Error, match=r"^batch: expected 1\.\.64"):
        monolss.detect_files("w.pth", str(tmp_path / "out"), images=str(tmp_path), intrinsics="700,700,600,180", batch=0)


def test_paths_may_be_path_objects(tmp_path):
    with pytest.raises(monolss.Error, match="not a directory"):
        monolss.evaluate(tmp_path / "no_labels", tmp_path)
    summary = monolss.synth.scenes(tmp_path / "synthetic", frames=1, size=(320, 128))
    assert summary["frames"] == 1 and (tmp_path / "synthetic" / "training" / "label_2" / "000000.txt").is_file()


def test_reprs_show_the_content(tmp_path):
    refiner = monolss.Refiner(sigmas={"ground": 0.3}, sequence=True, window=5)
    assert repr(refiner) == ("Refiner(enable=[], disable=[], sigmas={'ground': 0.3}, loss='cauchy', loss_scale=1.0, "
                             "max_iterations=None, threads=1, use_depth_samples=True, depth_sigma_scale=1.0, "
                             "sequence=True, window=5)")
    monolss.synth.scenes(str(tmp_path / "s"), frames=2, size=(320, 128))
    labels = str(tmp_path / "s" / "training" / "label_2")
    result = monolss.evaluate(labels, labels, classes=["Car"])
    assert "Car" in repr(result) and "frames" in repr(result)
    assert pickle.loads(pickle.dumps(result)).table() == result.table()
