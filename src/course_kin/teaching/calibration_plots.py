"""The figures of a calibration report: the residual of every pose before and after, their
histogram after, and the correlation matrix of the identified unknowns."""

from __future__ import annotations

import numpy as np


def residual_figures(result):
    """Two figures: the residual of each pose before (the nominal model at its registered
    base and tool) and after the calibration, log scale, outliers marked; and the histogram of
    the residuals after. Returns ``(fig_poses, fig_histogram)``."""
    import matplotlib.pyplot as plt

    before = np.asarray(result.residuals_before_mm, dtype=float)
    after = np.asarray(result.residuals_mm, dtype=float)
    fig, ax = plt.subplots(figsize=(7.0, 2.8))
    poses = np.arange(len(after))
    ax.semilogy(poses, np.maximum(before, 1e-6), ".", color="tab:red",
                label="before (nominal, registered)")
    ax.semilogy(poses, np.maximum(after, 1e-6), ".", color="tab:blue", label="after")
    if result.outliers:
        out = list(result.outliers)
        ax.semilogy(out, np.maximum(after[out], 1e-6), "x", color="black", label="outliers")
    ax.set_xlabel("pose (0-based)")
    ax.set_ylabel("position residual (mm)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    hist, hax = plt.subplots(figsize=(4.5, 2.8))
    keep = np.delete(after, list(result.outliers)) if result.outliers else after
    hax.hist(keep * 1000.0, bins=30, color="tab:blue")
    hax.set_xlabel("position residual after, inliers (µm)")
    hax.set_ylabel("poses")
    hist.tight_layout()
    return fig, hist


def correlation_figure(result):
    """The correlation matrix of the identifiable unknowns, as an image with its names."""
    import matplotlib.pyplot as plt

    corr = result.correlation
    names = np.array(result.identifiability.parameters)
    ok = np.isfinite(np.diag(corr)) if corr is not None else np.zeros(0, dtype=bool)
    fig, ax = plt.subplots(figsize=(5.2, 4.4))
    if corr is not None and ok.any():
        image = ax.imshow(corr[np.ix_(ok, ok)], vmin=-1, vmax=1, cmap="coolwarm")
        ax.set_xticks(range(int(ok.sum())), names[ok], rotation=90, fontsize=7)
        ax.set_yticks(range(int(ok.sum())), names[ok], fontsize=7)
        fig.colorbar(image, ax=ax, label="correlation")
    ax.set_title("correlations of the identified unknowns", fontsize=9)
    fig.tight_layout()
    return fig
