"""Digests and comparisons of recorded results, for regression files and engine-equality checks.

A summary keeps, for every recorded variable, the SHA-256 of its whole float64 series (the
bit-for-bit claim) and every EVERY-th sample plus the last (the claim "to 1e-12", measured
against the largest magnitude of the series, for when the arithmetic order changed).
"""
from __future__ import annotations

import hashlib

import numpy as np

EVERY = 50


def digest(a) -> str:
    return hashlib.sha256(np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes()).hexdigest()


def _picks(n):
    return sorted(set(range(0, n, EVERY)) | {n - 1}) if n else []


def summarize(res) -> dict:
    # "names": a summary written after the renames of regression.RENAMED holds today's names and signs
    out = {"n": int(len(res.time)), "names": "current", "time": {"sha256": digest(res.time)}, "vars": {}}
    for name in res.names:
        x = np.asarray(res[name], dtype=np.float64)
        # sha256_z: the same with -0.0 read as 0.0, for outputs whose sign convention changed
        out["vars"][name] = {"sha256": digest(x), "sha256_z": digest(x + 0.0), "scale": float(np.max(np.abs(x))) if len(x) else 0.0,
                             "samples": [float(v) for v in x[_picks(len(x))]]}
    return out


def compare(ref: dict, res, renamed=None) -> dict:
    """Results against a summary: {'bitwise': bool, 'worst': (variable, relative difference)}.
    renamed: old name -> (new name, factor), for outputs renamed or re-signed since the
    summary was written (a factor of -1 is exact, so it keeps a bit-for-bit claim); not applied to
    a summary that says it holds today's names."""
    renamed = {} if ref.get("names") == "current" else (renamed or {})
    if len(res.time) != ref["n"]:
        return {"bitwise": False, "worst": ("rows", float("inf"))}
    bitwise = digest(res.time) == ref["time"]["sha256"]
    worst = ("", 0.0)
    for name, r in ref["vars"].items():
        new, factor = renamed.get(name, (name, 1.0))
        x = np.asarray(res[new], dtype=np.float64) * factor
        if digest(x) == r["sha256"] or (factor != 1.0 and digest(x + 0.0) == r.get("sha256_z")):
            continue
        bitwise = False
        d = float(np.max(np.abs(x[_picks(len(x))] - np.asarray(r["samples"])))) / max(r["scale"], 1e-300)
        if d > worst[1]:
            worst = (name, d)
    return {"bitwise": bitwise, "worst": worst}
