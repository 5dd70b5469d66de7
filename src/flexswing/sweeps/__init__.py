"""Sweeps of many swings: grids, Latin hypercubes and club catalogs, resumable chunks, serial or Dask (:func:`sweep`)."""

from flexswing.sweeps.sweeps import *  # noqa: F401,F403  (the public names of the old flexswing.sweeps module)
from flexswing.sweeps.sweeps import sweep  # noqa: F401
