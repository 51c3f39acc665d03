"""SimResult: validation, unpacking, atomic save / load round trip, plotting."""

import matplotlib
import numpy as np
import pytest
from numpy.testing import assert_array_equal

from adaug.errors import DimensionError
from adaug.sim import SimResult


def _result():
    t = np.arange(5) * 0.1
    x = np.arange(10.0).reshape(5, 2)
    return SimResult(t, {"x": x, "u": np.sin(t)},
                     {"T": 0.1, "components": {"x": ["a", "b"]}, "gain": np.float64(2.0),
                      "vec": np.array([1.0, 2.0])})


def test_unpacks_and_is_read_only():
    r = _result()
    t, signals = r
    assert t.shape == (5,) and signals["x"].shape == (5, 2) and len(r) == 5
    with pytest.raises(ValueError):
        r["x"][0, 0] = 1.0
    with pytest.raises(TypeError):
        signals["y"] = t
    with pytest.raises(AttributeError):
        r.t = t


def test_validation():
    with pytest.raises(DimensionError, match=r"signal 'u' must have shape \(3,\)"):
        SimResult(np.arange(3.0), {"u": np.zeros(4)})
    with pytest.raises(DimensionError, match="one-dimensional"):
        SimResult(np.zeros((3, 1)), {})
    with pytest.raises(ValueError, match="strictly increasing"):
        SimResult(np.array([0.0, 0.0]), {})
    with pytest.raises(ValueError, match="signal names"):
        SimResult(np.arange(2.0), {"_metadata": np.zeros(2)})
    with pytest.raises(KeyError, match="no signal 'y'"):
        _result()["y"]


def test_save_load_round_trip(tmp_path):
    r = _result()
    path = r.save(tmp_path / "runs", "case1")
    assert path == tmp_path / "runs" / "case1.npz"
    with np.load(path) as z:
        assert set(z.files) == {"t", "x", "u", "_metadata"}
    back = SimResult.load(path)
    assert_array_equal(back.t, r.t)
    for k in r.signals:
        assert_array_equal(back[k], r[k])
    assert back.metadata == {"T": 0.1, "components": {"x": ["a", "b"]}, "gain": 2.0,
                             "vec": [1.0, 2.0]}
    # overwrite in place, no temporary file left behind
    SimResult(r.t, {"u": np.zeros(5)}).save(tmp_path / "runs", "case1")
    assert set(SimResult.load(path).signals) == {"u"}
    assert [p.name for p in (tmp_path / "runs").iterdir()] == ["case1.npz"]


def test_plot_with_agg(tmp_path):
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = _result()
    ax = r.plot()
    assert [line.get_label() for line in ax.get_lines()] == ["a", "b", "u"]
    fig, ax2 = plt.subplots()
    assert r.plot("u", ax=ax2) is ax2 and len(ax2.get_lines()) == 1
    fig.savefig(tmp_path / "u.png")
    plt.close("all")
    with pytest.raises(KeyError, match="no signal"):
        r.plot(["nope"])
