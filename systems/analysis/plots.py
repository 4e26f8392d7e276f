"""PNG plots of a run: time histories, DTE, phase plot, spectrum (matplotlib, Agg backend:
no screen needed)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .metrics import spectrum  # noqa: E402


def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def _label(results, name):
    u = results.units.get(name, "")
    return f"{name} [{u}]" if u else name


def time_histories(results, names, path, title=""):
    fig, axes = plt.subplots(len(names), 1, figsize=(10, 1.9 * len(names) + 0.6), sharex=True, squeeze=False)
    for ax, n in zip(axes[:, 0], names):
        ax.plot(results.time, results[n], lw=0.7)
        ax.set_ylabel(_label(results, n), fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    return _save(fig, path)


def dte(results, names, path, backlash=(), title="Dynamic transmission error"):
    """backlash: the total backlashes b whose limits +-b/2 are drawn."""
    fig, ax = plt.subplots(figsize=(10, 4))
    for n in names:
        ax.plot(results.time, 1e6 * results[n], lw=0.7, label=n)
    for b in backlash:
        for s in (-0.5, 0.5):
            ax.axhline(1e6 * s * b, color="k", ls="--", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("DTE [um]")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    ax.set_title(title + ("  (dashed: backlash limits)" if backlash else ""))
    return _save(fig, path)


def phase(results, x, v, path, backlash=(), title="Phase plot"):
    fig, ax = plt.subplots(figsize=(6, 5))
    ax.plot(1e6 * results[x], results[v], lw=0.4)
    for b in backlash:
        for s in (-0.5, 0.5):
            ax.axvline(1e6 * s * b, color="k", ls="--", lw=0.8)
    ax.set_xlabel(f"{x} [um]")
    ax.set_ylabel(_label(results, v))
    ax.grid(alpha=0.3)
    ax.set_title(title)
    return _save(fig, path)


def spectra(results, names, path, fmax=None, title="Amplitude spectrum"):
    fig, axes = plt.subplots(len(names), 1, figsize=(10, 2.2 * len(names) + 0.6), squeeze=False)
    for ax, n in zip(axes[:, 0], names):
        f, a = spectrum(results.time, results[n])
        keep = f <= fmax if fmax else slice(None)
        ax.semilogy(f[keep], a[keep] + 1e-30, lw=0.7)
        ax.set_ylabel(_label(results, n), fontsize=8)
        ax.grid(alpha=0.3, which="both")
    axes[-1, 0].set_xlabel("frequency [Hz]")
    fig.suptitle(title)
    return _save(fig, path)
