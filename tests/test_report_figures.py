"""Pictures that answer the plant's question (issue 23 item 5): the figures of a life run drawn and
measured in matplotlib's own coordinates (every label's box inside its axes' box)."""

from __future__ import annotations

from pathlib import Path

import pytest

from cases.life import predict_life
from cases.report.life import plot_margins, plot_thickness
from cases.input.loader import load_case

LX200 = Path(__file__).resolve().parents[1] / "cases" / "lx200.toml"


@pytest.fixture(scope="module")
def pred():
    # the operating scene's margins run on past the life (every trip located): the labels of every trip
    return predict_life(load_case(LX200, ["jam.enabled=false", "life.locate_all_trips=true"]).deterministic())


@pytest.fixture
def kept(monkeypatch):
    """The figures the plot functions save (``cases.plotting.figure``: no pyplot), kept for inspection."""
    import matplotlib.figure

    figs = []
    save = matplotlib.figure.Figure.savefig

    def keep(self, *a, **k):
        figs.append(self)
        return save(self, *a, **k)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    return figs


def _inside(fig, ax, artists):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    r = canvas.get_renderer()
    box = ax.get_window_extent(r)
    for a in artists:
        e = a.get_window_extent(r)
        assert box.x0 - 1 <= e.x0 and e.x1 <= box.x1 + 1 and box.y0 - 1 <= e.y0 and e.y1 <= box.y1 + 1, a.get_text()


def test_trip_labels_stay_inside_the_frame(pred, kept, tmp_path):
    plot_margins(pred, tmp_path / "m.png")
    fig = kept[-1]
    ax = fig.axes[1]
    labels = [t for t in ax.texts if "trips" in t.get_text()]
    assert len(labels) == sum(c.trip_hours is not None for c in pred.criteria.values() if c.name in
                              ("weld_stress", "peak_stress", "thickness", "edge_recession", "tip_deflection"))
    assert any(t.get_text().startswith("edge_recession trips") for t in labels)
    _inside(fig, ax, labels)


def test_a_margin_below_1_when_new_says_why(pred, kept, tmp_path):
    plot_margins(pred, tmp_path / "m.png")
    legend = [t.get_text() for t in kept[-1].axes[1].get_legend().get_texts()]
    first = {n: pred.history[0].margins[n] for n in pred.criteria}
    for n, m0 in first.items():
        entry = next(t for t in legend if t.split(" ")[0] == n)
        assert (f"starts at {m0:.2f}: the operating load on the new flight" in entry) == (m0 < 0.995), entry


def test_a_stress_past_yield_is_marked_linear_elastic(pred, kept, tmp_path):
    top = max(s.max_von_mises_pa for s in pred.history)
    plot_margins(pred, tmp_path / "a.png", yield_pa=0.5 * top)
    plot_margins(pred, tmp_path / "b.png", yield_pa=2.0 * top)
    below, above = ([t.get_text() for t in f.axes[0].get_legend().get_texts()] for f in kept[-2:])
    assert any("above yield" in t and "linear-elastic" in t for t in below)
    assert not any("above yield" in t for t in above)


def test_thickness_plot_ends_at_the_life(pred, kept, tmp_path):
    plot_thickness(pred, tmp_path / "t.png")
    labels = [ln.get_label() for ln in kept[-1].axes[0].get_lines() if ln.get_label().endswith(")")
              or ln.get_label().endswith(" h")]
    hours = [float(lbl.split(" h")[0].replace(",", "")) for lbl in labels]
    assert max(hours) == pytest.approx(round(pred.life_hours))
    assert labels[-1] == f"{pred.life_hours:,.0f} h (the life)"
    assert pred.history[-1].hours > 1.5 * pred.life_hours  # the run went on; the plot did not
