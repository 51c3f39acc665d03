"""The scenario figures (adaug.paper.plots) read as a control reader needs them.

Properties of the figure objects, not pixels: the y - y_l panel holds y - y_l of every run, the
modes have distinct styles, the compared curves set their axis (the open loop off it), the
legend is off the data, the command does not jump at the horizon's end, the cart's runs are
drawn from their first sample, and an SVG is written beside the PNG. Short horizons keep the
file fast (the bottom disk's runs take about a second for 10 s).
"""

import dataclasses
import math

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_hex

from adaug.paper import get_scenario, run_scenario
from adaug.paper.plots import _STYLE, plot_scenario, scenario_figure
from adaug.sim.metrics import column

#: every test draws runs of the paper's scenarios (module fixtures of seconds)
pytestmark = pytest.mark.slow


def _short(case: str, name: str, t_final: float):
    scn = get_scenario(case, name)
    return run_scenario(dataclasses.replace(scn, t_final=t_final))


@pytest.fixture(scope="module")
def tracking():
    """The bottom disk's tracking up to 10 s: the horizon ends on a level switch, as the full
    40 s one does (10 s is half a period of the 20 s square wave)."""
    return _short("torsional-bottom", "tracking", 10.0)


@pytest.fixture(scope="module")
def disturbance():
    """The bottom disk under (35) for 6 s: the open loop is past 200 deg already."""
    return _short("torsional-bottom", "disturbance", 6.0)


@pytest.fixture(scope="module")
def cart():
    """The cart's regulation (60 s): the low-bandwidth LQG diverges at 17.6 s, the loop with
    the NN after its switch-off at 44.6 s (54.7 s)."""
    return run_scenario(get_scenario("cart-pendulum", "regulation"))


def _axis(fig, ylabel: str):
    (ax,) = [a for a in fig.axes if a.get_ylabel() == ylabel]
    return ax


def _label(sr, key: str) -> str:
    res = sr.results[key]
    return (res.metadata.get("label") or key) + (
        f" (diverged at {res.metadata['divergence_time']:.1f} s)" if res.diverged else "")


def _line(ax, label: str):
    (ln,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return ln


def _drawn(fig):
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return canvas.get_renderer()


def test_error_panel_is_y_minus_y_l_of_every_run(tracking):
    fig = scenario_figure(tracking)
    err, out = _axis(fig, "y - y_l [deg]"), _axis(fig, "angle [deg]")
    assert err.get_position().y1 <= out.get_position().y0  # under the output panel
    for key, res in tracking.results.items():
        ln = _line(err, _label(tracking, key))
        expected = np.degrees(np.asarray(res["y"], float) - np.asarray(res["y_l"], float))
        np.testing.assert_array_equal(ln.get_xdata(), res.t)
        np.testing.assert_allclose(ln.get_ydata(), expected, rtol=1e-12, atol=1e-12)


def _style(ln):
    # matplotlib reports every custom dash as "--"; the pattern (no public getter) tells them
    # apart
    return to_hex(ln.get_color()), ln.get_linestyle(), ln._unscaled_dash_pattern


def test_every_mode_has_its_own_colour_and_dash(tracking, disturbance, cart):
    seen = {}
    for sr in (tracking, disturbance, cart):
        fig = scenario_figure(sr)
        for key in sr.results:
            label = _label(sr, key)
            lines = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_label() == label]
            assert lines, key
            seen.setdefault(key, set()).update(_style(ln) for ln in lines)
    assert all(len(s) == 1 for s in seen.values()), seen  # one style per mode, every figure
    styles = [next(iter(s)) for s in seen.values()]
    assert len(set(styles)) == len(styles), seen
    assert {"adaptive", "nn-frozen", "nn-linearised", "linear", "linear-integral", "open",
            "linear-high-bandwidth"} <= set(seen)
    pairs = {(c, repr(d)) for c, d, _, _ in _STYLE.values()}
    assert len(pairs) == len(_STYLE)


def test_frozen_nn_is_drawn_thinner_on_top_of_the_linear_band(tracking):
    """Where the two coincide (the NN frozen at its initial weights), the thin dashes of
    nn-frozen stay visible on the wide pale band of the linear controller."""
    ax = scenario_figure(tracking).axes[0]
    lin, frz = _line(ax, _label(tracking, "linear")), _line(ax, _label(tracking, "nn-frozen"))
    assert frz.get_zorder() > lin.get_zorder() and frz.get_linewidth() < lin.get_linewidth()
    assert lin.get_alpha() < 1


def test_open_loop_has_its_own_panel_and_the_compared_curves_set_their_axis(disturbance):
    fig = scenario_figure(disturbance)
    compared, own = _axis(fig, "angle [deg]"), _axis(fig, "angle [deg]\n(open loop)")
    labels = [ln.get_label() for ln in compared.get_lines()]
    assert _label(disturbance, "open") not in labels
    lo, hi = compared.get_ylim()
    peaks = []
    for key, res in disturbance.results.items():
        if key == "open":
            continue
        y = _line(compared, _label(disturbance, key)).get_ydata()
        assert lo <= y.min() and y.max() <= hi, key
        peaks.append(np.abs(y).max())
    assert hi - lo < 1.3 * 2 * max(peaks)  # set by them: padded, not a wider default
    y_open = _line(own, _label(disturbance, "open")).get_ydata()
    assert y_open.max() > 3 * hi  # it would have squashed them
    assert own.get_ylim()[1] >= y_open.max()


@pytest.mark.parametrize("which", ["tracking", "disturbance", "cart"])
def test_legend_is_outside_every_axis(which, request):
    fig = scenario_figure(request.getfixturevalue(which))
    renderer = _drawn(fig)
    (legend,) = fig.legends
    box = legend.get_window_extent(renderer)
    assert all(not ax.get_legend() for ax in fig.axes)
    for ax in fig.axes:
        assert not box.overlaps(ax.get_window_extent(renderer)), ax.get_ylabel()


def test_command_has_no_jump_at_the_last_sample(tracking):
    """The horizon ends on a level switch: the recorded y_c at the last sample is the next
    level (the command's own value there, which acts after the horizon). The drawn command is
    the held one up to t_N, and the last value is shown apart, not dropped."""
    scn, ref = tracking.scenario, tracking.results["adaptive"]
    y_c = column(ref, "y_c", 0)
    np.testing.assert_array_equal(y_c, scn.command(ref.t))  # recorded = the command
    assert abs(y_c[-1] - y_c[-2]) == pytest.approx(math.radians(20.0))  # the switch at t_N
    ax = scenario_figure(tracking).axes[0]
    line = _line(ax, "command y_c")
    x, y = line.get_xdata(), line.get_ydata()
    np.testing.assert_array_equal(x, ref.t)
    np.testing.assert_array_equal(y[:-1], np.degrees(y_c[:-1]))  # every held sample
    assert line.get_drawstyle() == "steps-post"
    assert y[-1] == y[-2]  # no step inside the last sample interval
    (last,) = [ln for ln in ax.get_lines() if ln.get_label().startswith("y_c at the last")]
    assert last.get_xdata()[0] == ref.t[-1]
    assert last.get_ydata()[0] == pytest.approx(math.degrees(y_c[-1]))


def test_cart_figure_starts_at_the_run_and_marks_controller_and_nn(cart):
    scn = cart.scenario
    fig = scenario_figure(cart)
    ax = _axis(fig, "x [m]")
    t_first = min(float(r.t[0]) for r in cart.results.values())
    assert t_first == scn.t0 == pytest.approx(7.8)  # the run starts with its controller
    for key, res in cart.results.items():
        for a in fig.axes:
            for ln in a.get_lines():
                if ln.get_label() == _label(cart, key):
                    assert ln.get_xdata()[0] == res.t[0], key
    assert ax.get_xlim()[0] == 0.0  # the paper's time axis, the unsimulated span shaded
    assert ax.get_xlim()[1] == pytest.approx(max(r.t[-1] for r in cart.results.values()))
    vlines = {float(ln.get_xdata()[0]) for ln in ax.get_lines()
              if len(ln.get_xdata()) == 2 and ln.get_xdata()[0] == ln.get_xdata()[1]}
    assert {scn.t0, scn.gate_off} <= vlines
    texts = " ".join(t.get_text() for a in fig.axes for t in a.texts)
    assert "controller on 7.8 s" in texts and "NN off 44.6 s" in texts


def test_diverged_runs_leave_the_compared_axis_for_a_full_scale_one(cart):
    """The low-bandwidth LQG's swings (0.4 m at 17.6 s) are drawn at full scale, the bounded
    runs (with the NN, the high-bandwidth LQG) set the x axis over the NN's window."""
    fig = scenario_figure(cart)
    ax, full = _axis(fig, "x [m]"), _axis(fig, "x [m]\n(full scale)")
    lin = _label(cart, "linear")
    assert lin not in [ln.get_label() for ln in ax.get_lines()]
    assert np.abs(_line(full, lin).get_ydata()).max() > 0.3
    lo, hi = ax.get_ylim()
    assert hi - lo < 0.1  # the regulation's centimetres, not the track's 0.8 m
    # the loop with the NN, divergent after the window, at full strength up to the window's
    # end and inside the limits there; its divergence faint (and clipped) after it
    res = cart.results["adaptive"]
    assert res.diverged and res.metadata["divergence_time"] > cart.scenario.gate_off
    y = _line(ax, _label(cart, "adaptive")).get_ydata()
    assert len(y) == np.searchsorted(res.t, cart.scenario.gate_off, side="right")
    assert lo <= y.min() and y.max() <= hi
    faint = [ln for ln in ax.get_lines() if ln.get_label().startswith("_")
             and len(ln.get_xdata()) > 2 and ln.get_xdata()[-1] == res.t[-1]
             and ln.get_color() == _line(ax, _label(cart, "adaptive")).get_color()]
    assert faint and faint[0].get_alpha() < 0.5
    assert _label(cart, "adaptive") in [ln.get_label() for ln in full.get_lines()]


def test_plot_scenario_writes_png_and_svg(tracking, tmp_path):
    png = plot_scenario(tracking, tmp_path / "sub" / "fig.png")
    assert png == tmp_path / "sub" / "fig.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    svg = png.with_suffix(".svg")
    assert "<svg" in svg.read_text()[:2000]
