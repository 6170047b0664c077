"""Fitting Euler angles to noisy measured rotation matrices (least squares on SO(3))."""

from .least_squares import FitResult, fit

__all__ = ["FitResult", "fit"]
