"""The report's figures: phase beside every FRF, legends off the curves, matching colours.

Reference FRF: the single-degree-of-freedom receptance H = 1/(k − m ω² + i c ω), whose
phase is 0 at ω → 0, −90° at ω = √(k/m) and → −180° above it (Ewins, *Modal Testing*,
2000, section 2.2).
"""

from __future__ import annotations

import numpy as np
import pytest

from flexpkm.analysis.dynamic_stiffness import FRFResult
from flexpkm.plotting import pyplot


def _sdof(omega: np.ndarray, k: float = 4.0e6, m: float = 10.0, zeta: float = 0.02) -> np.ndarray:
    c = 2.0 * zeta * np.sqrt(k * m)
    return 1.0 / (k - m * omega**2 + 1j * c * omega)


@pytest.fixture
def frf() -> FRFResult:
    w = 2 * np.pi * np.linspace(1.0, 300.0, 600)
    H = np.zeros((3, 3, w.size), complex)
    for i, k in enumerate((4.0e6, 6.0e6, 9.0e6)):
        H[i, i] = _sdof(w, k)
    H[0, 1] = H[1, 0] = 1e-12 * _sdof(w)  # a cross term that vanishes to rounding
    return FRFResult(
        omega=w,
        H=H,
        labels=("x", "y", "z"),
        modes_hz=np.array([100.0]),
        method="modal",
        point="tcp",
    )


def test_phase_of_a_receptance_goes_through_minus_90_at_resonance() -> None:
    from flexpkm.plotting.fem import phase_deg

    wn = np.sqrt(4.0e6 / 10.0)
    w = np.array([1e-3 * wn, wn, 1e3 * wn])
    ph = phase_deg(_sdof(w), floor=0.0)
    assert ph[0] == pytest.approx(0.0, abs=0.01)
    assert ph[1] == pytest.approx(-90.0, abs=1e-9)
    assert ph[2] == pytest.approx(-180.0, abs=0.01)
    # below the floor (relative to a reference magnitude) the phase is not drawn
    h = _sdof(w)
    assert np.isnan(phase_deg(h)[2])  # 1e-6 of the static value, below 1e-5 of the peak
    masked = phase_deg(h, floor=1e-5, reference=float(np.abs(h).max()) * 1e9)
    assert np.isnan(masked).all()
    assert np.isnan(phase_deg(np.zeros(3))).all()


def test_plot_frf_draws_the_phase_when_asked(frf: FRFResult) -> None:
    from flexpkm.plotting import new_figure
    from flexpkm.plotting.fem import plot_frf

    fig, (mag, ph) = new_figure(2, 1)
    out = plot_frf(frf, mag, phase_ax=ph)
    assert out is mag
    assert len(ph.lines) == len(mag.lines) == 3
    for a, b in zip(mag.lines, ph.lines, strict=True):
        assert a.get_color() == b.get_color()
    assert ph.get_ylabel() == "phase [deg]"
    y = ph.lines[0].get_ydata()
    assert np.nanmin(y) >= -180.0 and np.nanmax(y) <= 180.0
    # without phase_ax nothing changes for the existing callers
    fig2, ax2 = new_figure()
    plot_frf(frf, ax2)
    assert len(fig2.axes) == 1
    pyplot().close(fig)
    pyplot().close(fig2)


def test_configuration_frfs_have_a_phase_row(frf: FRFResult) -> None:
    import dataclasses
    from types import SimpleNamespace

    from flexpkm.plotting.machine import plot_configuration_frfs

    H = np.array(frf.H)
    H[0, 1] = _sdof(frf.omega)  # a configuration whose cross term does not vanish
    coupled = dataclasses.replace(frf, H=H)
    study = SimpleNamespace(configurations=("Home", "AA"), frfs=(frf, coupled))
    axes = plot_configuration_frfs(study, [(0, 0), (0, 1)], title="t")  # type: ignore[arg-type]
    assert axes.shape == (2, 2)
    for col in range(2):
        assert len(axes[1, col].lines) == 2
        assert axes[1, col].get_ylabel() == "phase [deg]"
        mag, ph = axes[0, col].lines, axes[1, col].lines
        assert [a.get_color() for a in mag] == [b.get_color() for b in ph]
    # Home's vanishing cross term is below the panel's window: its phase (noise) is not drawn
    home, aa = axes[1, 1].lines
    assert np.isnan(home.get_ydata()).all()
    assert np.isfinite(aa.get_ydata()).all()
    assert np.isfinite(axes[1, 0].lines[0].get_ydata()).any()
    pyplot().close(axes[0, 0].figure)


def test_architecture_frfs_have_a_phase_row(frf: FRFResult) -> None:
    from types import SimpleNamespace

    from flexpkm.plotting import new_figure
    from flexpkm.plotting.machine import plot_architectures

    cmp = SimpleNamespace(names=("a", "b"), frfs=(frf, frf))
    axes = plot_architectures(cmp)  # type: ignore[arg-type]
    assert axes.shape == (2, 3)
    for col in range(3):
        assert len(axes[0, col].lines) == len(axes[1, col].lines) == 2
        assert axes[1, col].get_ylabel() == "phase [deg]"
    pyplot().close(axes[0, 0].figure)
    # three axes (the CLI's 'redundancy --architectures --plot'): magnitude only, as before
    fig, three = new_figure(1, 3)
    plot_architectures(cmp, three)  # type: ignore[arg-type]
    assert all(len(a.lines) == 2 for a in three)
    pyplot().close(fig)


def test_shape_figure_legend_is_off_the_axes() -> None:
    from flexpkm.beams.shapes import SHAPES, LinkProperties, shape_sweep
    from flexpkm.models import load_model
    from flexpkm.plotting.shapes import shape_frequency_figure

    link = LinkProperties.from_model(load_model("mmt", kind="pkm"))
    sweeps = [shape_sweep(name, np.logspace(-3, 2, 5), 2) for name in SHAPES]
    fig = shape_frequency_figure(sweeps, link)
    assert all(ax.get_legend() is None for ax in fig.axes)
    assert len(fig.legends) == 1
    assert len(fig.legends[0].get_texts()) == len(SHAPES)
    fig.canvas.draw()
    legend_box = fig.legends[0].get_window_extent()
    for ax in fig.axes:  # below the panels, not over them
        assert legend_box.y1 <= ax.get_window_extent().y0
    pyplot().close(fig)


def test_stepped_and_uniform_mode_r_share_a_colour() -> None:
    from flexpkm.models import load_model
    from flexpkm.piezo import build_smartlink
    from flexpkm.plotting import new_figure
    from flexpkm.plotting.smartlink import plot_shapes

    mdl = load_model("smartlink", kind="smartlink")
    fig, ax = new_figure()
    plot_shapes(build_smartlink(mdl, n_modes=3), ax)
    plot_shapes(build_smartlink(mdl, n_modes=3, uniform=True), ax, label="uniform ")
    stepped, uniform = ax.lines[:3], ax.lines[3:6]
    for r in range(3):
        assert stepped[r].get_color() == uniform[r].get_color()
        assert stepped[r].get_linestyle() != uniform[r].get_linestyle()
    assert len({line.get_color() for line in stepped}) == 3
    pyplot().close(fig)
