"""Plots of host-tool results (matplotlib, headless)."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_pullup(series: dict, path: str, title: str = "") -> None:
    """Control and state histories of a pull-up, as the seed's figures 4.2-4.5."""
    t = series["t"]
    panels = [("U", "pump rate U = dW_m/dt (m/s^3)", 1.0), ("alpha", "angle of attack (deg)", 180 / np.pi),
              ("V", "speed V (m/s)", 1.0), ("gamma", "glide angle (deg)", 180 / np.pi),
              ("W_m", "net weight W_m (m/s^2)", 1.0)]
    if "theta" in series:
        panels += [("theta", "pitch (deg)", 180 / np.pi), ("r1x", "mass position (cm)", 100.0)]
    fig, axes = plt.subplots(len(panels), 1, figsize=(7, 1.8 * len(panels)), sharex=True)
    for ax, (key, label, k) in zip(axes, panels):
        ax.plot(t, k * np.asarray(series[key]))
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
