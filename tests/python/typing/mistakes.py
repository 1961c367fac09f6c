"""Calls that are wrong: `mypy --strict` must report each line marked "error" (test_typing.py), so
that the stubs are known to carry real types, not Any."""
import monolss
from monolss.compat import traveller59

result = monolss.evaluate("gt", "dt", threads="2")  # error: str for int
monolss.evaluate_frames([], [], classes=["Car"])  # error: dimensions missing
value: str = result.ap("Car")  # error: float is not str
monolss.Refiner(sigma={"ground": 0.3})  # error: no such keyword
monolss.Detector("w.pth").detect("image.png")  # error: a path is not an image array
number: int = traveller59.get_official_eval_result([], [], "Car")  # error: it returns str
