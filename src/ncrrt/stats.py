"""The statistics of the report: intervals and Fisher's exact test, in plain numpy."""

from __future__ import annotations

import math

import numpy as np


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """95% Wilson score interval of a proportion k / n ((nan, nan) when n == 0)."""
    if n == 0:
        return (math.nan, math.nan)
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, centre - half), min(1.0, centre + half))


def bootstrap_mean(x, *, reps: int = 2000, seed: int = 0) -> tuple[float, float]:
    """95% percentile bootstrap interval of the mean (fixed seed: the report is
    reproducible). (nan, nan) for fewer than two values."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return (math.nan, math.nan)
    rng = np.random.default_rng(seed)
    means = x[rng.integers(0, len(x), size=(reps, len(x)))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return (float(lo), float(hi))


def fisher_exact(a: int, b: int, c: int, d: int) -> float:
    """Two-sided p-value of Fisher's exact test on the table [[a, b], [c, d]]: the sum
    of the probabilities of every table with the same margins that is no more likely
    than the observed one."""
    r1, r2, c1 = a + b, c + d, a + c
    n = r1 + r2
    denom = math.comb(n, c1)
    if denom == 0:
        return 1.0

    def prob(x: int) -> float:
        return math.comb(r1, x) * math.comb(r2, c1 - x) / denom

    observed = prob(a)
    lo, hi = max(0, c1 - r2), min(r1, c1)
    p = sum(q for x in range(lo, hi + 1) if (q := prob(x)) <= observed * (1 + 1e-7))
    return min(1.0, p)


def otsu_threshold(values, edges) -> float:
    """The bin edge that best splits `values` into two groups (Otsu's method: the largest
    between-group variance of the histogram on `edges`). The paper read a threshold off
    each histogram by eye; this reads one off automatically. nan for no values."""
    v = np.asarray(values, dtype=float)
    if len(v) == 0:
        return math.nan
    counts, edges = np.histogram(v, bins=edges)
    centres = 0.5 * (edges[:-1] + edges[1:])
    best, best_t = -1.0, float(edges[len(edges) // 2])
    total = counts.sum()
    for i in range(1, len(counts)):
        w0, w1 = counts[:i].sum(), counts[i:].sum()
        if w0 == 0 or w1 == 0:
            continue
        m0 = (counts[:i] * centres[:i]).sum() / w0
        m1 = (counts[i:] * centres[i:]).sum() / w1
        between = w0 * w1 * (m0 - m1) ** 2 / total**2
        if between > best:
            best, best_t = between, float(edges[i])
    return best_t
