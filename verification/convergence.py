"""Helpers shared by the verification cases."""
import numpy as np


def fit_order(h, e):
    """Least-squares slope of log e against log h (the measured order); zero
    errors are left out."""
    h, e = np.asarray(h, float), np.asarray(e, float)
    ok = e > 0
    return float(np.polyfit(np.log(h[ok]), np.log(e[ok]), 1)[0])
