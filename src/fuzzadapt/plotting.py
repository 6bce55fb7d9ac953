"""Figures in the layout of the paper's Figs. 1-4 (only this module and report/cli import matplotlib).

(a) e1 dotted and e1' solid; (b) e2 and e2'; (c) v1 dotted and v2 solid over [0, 10];
(d) the same over [0.5, 10].
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

from .simulation.result import atomic_write  # noqa: E402

__all__ = ["paper_figure", "save_figure"]


def paper_figure(result, title="", zoom_from=0.5):
    """A 2x2 figure of ``result`` as the paper lays out its figures; returns the Figure."""
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), constrained_layout=True)
    t = result.t
    for i, ax in enumerate(axes[0][: min(2, result.p)]):
        ax.plot(t, result.e[:, i], ":", color="C0", label=f"$e_{i + 1}$")
        if result.relative_degrees[i] > 1:
            ax.plot(t, result.error_derivative(i, 1), "-", color="C3", lw=1.0, label=rf"$\dot e_{i + 1}$")
        ax.set_title(f"({'ab'[i]}) tracking errors, output {i + 1}")
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    styles = [":", "-", "--", "-."]
    for ax, start, tag in ((axes[1][0], t[0] if t.size else 0.0, "c"), (axes[1][1], zoom_from, "d")):
        mask = result.window(start)
        for i in range(result.p):
            ax.plot(t[mask], result.v[mask, i], styles[i % 4], lw=1.0, label=f"$v_{i + 1}$")
        span = f"t in [{start:g}, {t[-1]:g}]" if t.size else ""
        ax.set_title(f"({tag}) control inputs, {span}")
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right")
        ax.grid(alpha=0.3)
    status = "" if result.success else f"  [{result.message}]"
    fig.suptitle(f"{title}{status}")
    return fig


def save_figure(fig, path, dpi=110):
    """Write a figure as PNG without leaving a half-written file."""
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=dpi, format="png"))
    plt.close(fig)
