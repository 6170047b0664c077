"""Fitting Euler angles to noisy measured rotation matrices (least squares on SO(3)).

* :func:`fit`: one matrix or a batch, with standard errors and the lock diagnosis;
* :func:`fit_series`: a time series with continuity through the lock;
* :func:`read_matrices`: ``.npy``, CSV and JSON input.
"""

from .io import read_matrices
from .least_squares import FitResult, fit
from .series import SeriesResult, fit_series

__all__ = ["FitResult", "SeriesResult", "fit", "fit_series", "read_matrices"]
