"""Sums over a window of rows handed in a block at a time (Results.chunks), so that a metric of a
long run reads its file in blocks instead of holding its columns: the total of each quantity,
its extremes, and its sums over `batches` equal parts of the window (the batch means of
metrics.ms_ratio_interval).  One block (a run in memory) gives the very bits numpy's mean of the
whole arrays gives; several give the same numbers to rounding (sums of block sums)."""
from __future__ import annotations

import numpy as np


class Sums:
    """n: the window's rows; batches: equal parts of its first batches * (n // batches) rows (the
    rest of the rows count in the totals, not in the batches)."""

    def __init__(self, n, batches=10):
        self.n, self.batches = int(n), int(batches)
        self.per = self.n // self.batches if self.batches else 0  # rows per batch
        self.total, self.head, self.batch, self.max, self.min = {}, {}, {}, {}, {}

    def add(self, i0, **values):
        """values: name -> the block's values, rows i0, i0 + 1, ... of the window."""
        for k, v in values.items():
            v = np.asarray(v)
            if k not in self.total:
                self.total[k], self.head[k], self.batch[k] = 0.0, 0.0, np.zeros(self.batches)
                self.max[k], self.min[k] = -np.inf, np.inf
            if not v.size:
                continue
            self.total[k] += float(np.sum(v))
            self.max[k] = max(self.max[k], float(np.max(v)))
            self.min[k] = min(self.min[k], float(np.min(v)))
            if self.per:
                head_end = self.per * self.batches - i0  # the batches' rows within this block
                if head_end > 0:
                    self.head[k] += float(np.sum(v[:head_end]))
                for b in range(max(i0 // self.per, 0), min((i0 + len(v) - 1) // self.per + 1, self.batches)):
                    lo, hi = max(b * self.per - i0, 0), min((b + 1) * self.per - i0, len(v))
                    self.batch[k][b] += float(np.sum(v[lo:hi]))

    def mean(self, k) -> float:
        return self.total[k] / self.n if self.n else float("nan")

    def batch_means(self, k):
        return self.batch[k] / self.per

    def head_mean(self, k) -> float:
        """The mean over the batches' rows."""
        return self.head[k] / (self.per * self.batches)
