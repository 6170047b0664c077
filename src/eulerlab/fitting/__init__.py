"""Fitting Euler angles to noisy measured rotation matrices (least squares on SO(3)).

* :func:`fit`: one matrix or a batch, with standard errors and the lock diagnosis;
* :func:`fit_vectors`: the same from vector observations (Wahba's problem, Shuster's covariance);
* :func:`fit_series` / :func:`fit_series_vectors`: a time series with continuity through the lock;
* :func:`search` / :func:`global_search` (nlopt): gimbal limits, constraints, every class member;
* :func:`posterior` (emcee, or exact draws): what the data can and cannot say about the angles near
  the lock; :func:`posterior_vectors` the same from vector observations;
* :func:`read_matrices`: ``.npy``, CSV and JSON input.
"""

from ..io import read_matrices
from .least_squares import FitResult, fit
from .posterior import PosteriorResult, posterior, posterior_vectors
from .search import Minimum, SearchResult, global_search, search
from .series import SeriesResult, fit_series, fit_series_vectors
from .vectors import fit_vectors

__all__ = ["FitResult", "Minimum", "PosteriorResult", "SearchResult", "SeriesResult", "fit", "fit_series",
           "fit_series_vectors", "fit_vectors", "global_search", "posterior", "posterior_vectors", "read_matrices",
           "search"]
