"""The statistics of the report: intervals and Fisher's exact test, from scipy.stats.

The signatures are the report's; the numbers are scipy's (`fisher_exact`,
`binomtest(...).proportion_ci(method="wilson")`, `bootstrap`).
"""

from __future__ import annotations

import inspect
import math

import numpy as np
from scipy import special
from scipy import stats as st

# scipy >= 1.15 takes `rng`; older releases take `random_state` (both accept a Generator)
_RNG_KW = "rng" if "rng" in inspect.signature(st.bootstrap).parameters else "random_state"


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a proportion k / n at the two-sided level of the normal
    quantile `z` (95% by default); (nan, nan) when n == 0."""
    if n == 0:
        return (math.nan, math.nan)
    level = float(special.erf(z / math.sqrt(2.0)))
    ci = st.binomtest(int(k), int(n)).proportion_ci(confidence_level=level, method="wilson")
    return (max(0.0, float(ci.low)), min(1.0, float(ci.high)))


def bootstrap_mean(x, *, reps: int = 2000, seed: int = 0) -> tuple[float, float]:
    """95% percentile bootstrap interval of the mean with `reps` resamples (fixed seed:
    the report is reproducible). (nan, nan) for fewer than two values."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2:
        return (math.nan, math.nan)
    if np.all(x == x[0]):  # every resample has the same mean
        return (float(x[0]), float(x[0]))
    res = st.bootstrap(
        (x,),
        np.mean,
        n_resamples=reps,
        confidence_level=0.95,
        method="percentile",
        vectorized=True,
        **{_RNG_KW: np.random.default_rng(seed)},
    )
    ci = res.confidence_interval
    return (float(ci.low), float(ci.high))


def fisher_exact(a: int, b: int, c: int, d: int) -> float:
    """Two-sided p-value of Fisher's exact test on the table [[a, b], [c, d]]: the sum
    of the probabilities of every table with the same margins that is no more likely
    than the observed one (scipy.stats.fisher_exact)."""
    return float(min(1.0, st.fisher_exact([[a, b], [c, d]], alternative="two-sided").pvalue))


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
