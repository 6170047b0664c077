"""Fitting Euler angles to noisy measured rotation matrices (least squares on SO(3)).

* :func:`fit`: one matrix or a batch, with standard errors and the lock diagnosis;
* :func:`fit_vectors`: the same from vector observations (Wahba's problem, Shuster's covariance);
* :func:`fit_quaternions`: the same from measured quaternions (their own rotations, the Cramér-Rao
  covariance of component noise);
* :func:`fit_series` / :func:`fit_series_vectors` / :func:`fit_series_quaternions`: a time series
  with continuity through the lock;
* :func:`search` / :func:`global_search` (nlopt): gimbal limits, constraints, every class member;
* :func:`posterior` (emcee, or exact draws): what the data can and cannot say about the angles near
  the lock; :func:`posterior_vectors` the same from vector observations, :func:`posterior_quaternions`
  from one or several noisy quaternions;
* :func:`read_matrices`: ``.npy``, CSV and JSON input;
* :func:`corner_plot`, :func:`series_plot`, :func:`swing_plot`: the figures (matplotlib, PNG).

The results (:class:`FitResult`, :class:`SeriesResult`, :class:`PosteriorResult`,
:class:`SearchResult`, :class:`Minimum`) are frozen records; a fit's rows are written out by
:meth:`FitResult.json_rows` (``eulerlab fit --json``) and :meth:`FitResult.columns` (Zarr, Parquet,
the HTML report).

Where each job lives: ``_results`` (the result types and their serialisation), ``_closed_form``
(the SVD projection and the covariance maps), ``_iterative`` (the optimistix programs, jax),
``_robust`` (robust losses of matrices), ``_jacobian`` (the body-frame Jacobian), ``_fit`` (the
:func:`fit` dispatcher), ``_vectors``, ``_series``, ``_search``, ``_posterior``, ``_plots``.
"""

from ..io import read_matrices
from ._fit import fit
from ._plots import corner_plot, series_plot, swing_plot
from ._posterior import posterior, posterior_vectors
from ._quaternions import fit_quaternions, posterior_quaternions
from ._results import FitResult, Minimum, PosteriorResult, SearchResult, SeriesResult
from ._search import global_search, search
from ._series import fit_series, fit_series_quaternions, fit_series_vectors
from ._vectors import fit_vectors

__all__ = ["FitResult", "Minimum", "PosteriorResult", "SearchResult", "SeriesResult", "corner_plot", "fit",
           "fit_quaternions", "fit_series", "fit_series_quaternions", "fit_series_vectors", "fit_vectors",
           "global_search", "posterior", "posterior_quaternions", "posterior_vectors", "read_matrices", "search",
           "series_plot", "swing_plot"]
