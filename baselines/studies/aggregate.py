"""Aggregation over runs, as every study reports it: mean +- sd, and the interquartile mean with
its stratified bootstrap interval and the probability of improvement (Agarwal et al.,
NeurIPS 2021, "Deep RL at the edge of the statistical precipice"; rliable's methods), over
scores of shape (runs, conditions)."""

from __future__ import annotations

import numpy as np
from scipy.stats import trim_mean


def mean_sd(values, key, scale=1.0, digits=1) -> str:
    """``values``' ``key`` as mean +- sd (one value alone; "-" if none is a number)."""
    v = np.array([x.get(key, np.nan) for x in values], float) * scale
    if np.all(np.isnan(v)):
        return "-"
    if len(v) == 1:
        return f"{v[0]:.{digits}f}"
    return f"{np.nanmean(v):.{digits}f} +- {np.nanstd(v):.{digits}f}"


BOOTSTRAP_RESAMPLES = 2000


def stratified_resamples(scores: np.ndarray, rng: np.random.Generator, picks: np.ndarray | None = None) -> np.ndarray:
    """:data:`BOOTSTRAP_RESAMPLES` copies of ``scores`` (runs, conditions), the runs drawn with
    replacement within each condition (``picks``: given draws of :func:`stratified_picks`, to
    resample two scores of the same runs alike)."""
    picks = stratified_picks(scores.shape, rng) if picks is None else picks
    return np.take_along_axis(np.broadcast_to(scores, picks.shape), picks, axis=1)


def stratified_picks(shape: tuple[int, int], rng: np.random.Generator) -> np.ndarray:
    """The run indices of :data:`BOOTSTRAP_RESAMPLES` stratified resamples of (runs, conditions)."""
    return rng.integers(0, shape[0], (BOOTSTRAP_RESAMPLES, *shape))


def iqm_band(data: np.ndarray, rng: np.random.Generator, confidence: float = 0.95):
    """IQM over the first axis (runs) of ``data`` (runs, points), and its bootstrap band at each
    point (the runs resampled whole, so a curve stays one run's): (iqm, low, high)."""
    picks = rng.integers(0, data.shape[0], (BOOTSTRAP_RESAMPLES, data.shape[0]))
    resampled = trim_mean(data[picks], 0.25, axis=1)  # (resamples, points)
    tail = 100 * (1 - confidence) / 2
    return trim_mean(data, 0.25, axis=0), *np.nanpercentile(resampled, [tail, 100 - tail], axis=0)


def iqm_interval(scores: np.ndarray, confidence: float = 0.95, seed: int = 0) -> tuple[float, float, float]:
    """The interquartile mean of ``scores`` (runs, conditions) and its stratified bootstrap
    confidence interval: runs resampled with replacement within each condition (Agarwal et
    al., NeurIPS 2021, "Deep RL at the edge of the statistical precipice"; rliable's method)."""
    scores = np.asarray(scores, float)
    resampled = stratified_resamples(scores, np.random.default_rng(seed))
    iqms = trim_mean(resampled.reshape(BOOTSTRAP_RESAMPLES, -1), 0.25, axis=1)
    tail = 100 * (1 - confidence) / 2
    return float(trim_mean(scores, 0.25, axis=None)), *map(float, np.percentile(iqms, [tail, 100 - tail]))


def probability_of_improvement(x: np.ndarray, y: np.ndarray, confidence: float = 0.95, seed: int = 0):
    """P(X > Y) of two groups' scores (runs, conditions): for each condition the chance that a
    run of X scores above a run of Y (ties count one half, the Mann-Whitney statistic), averaged
    over the conditions, with its stratified bootstrap interval (Agarwal et al. 2021;
    rliable's ``probability_of_improvement``)."""
    x, y = np.asarray(x, float), np.asarray(y, float)

    def poi(a, b):  # a (..., n, m), b (..., k, m)
        a, b = a[..., :, None, :], b[..., None, :, :]
        return np.mean((a > b) + 0.5 * (a == b), axis=(-3, -2, -1))

    rng = np.random.default_rng(seed)
    resampled = [stratified_resamples(v, rng) for v in (x, y)]
    tail = 100 * (1 - confidence) / 2
    return float(poi(x, y)), *map(float, np.percentile(poi(*resampled), [tail, 100 - tail]))
