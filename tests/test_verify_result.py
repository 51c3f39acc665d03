"""CheckResult: validated status, JSON-serialisable record."""

import json

import numpy as np
import pytest

from adaug.verify import CheckResult


def test_status_is_validated():
    with pytest.raises(ValueError, match="status must be one of holds, violated, inconclusive"):
        CheckResult(name="x", status="ok", margin=1.0)


def test_to_json_is_json_serialisable():
    r = CheckResult(name="x", status="holds", margin=np.float64(0.5),
                    numbers={"eig": np.array([-1 + 2j, -3.0]), "n": np.int64(3),
                             "ok": np.bool_(True), "nested": {"a": (1.0, np.float32(2.0))}},
                    method="m", detail="d")
    d = json.loads(json.dumps(r.to_json()))
    assert d["numbers"]["eig"][0] == {"re": -1.0, "im": 2.0}
    assert d["numbers"]["n"] == 3 and d["numbers"]["ok"] is True and d["margin"] == 0.5
    inf = CheckResult(name="x", status="holds", margin=float("inf")).to_json()
    assert json.loads(json.dumps(inf))["margin"] is None  # non-finite: null (adaug.io)
