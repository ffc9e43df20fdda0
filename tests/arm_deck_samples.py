"""Deck samples for the arm tests: the DeckMotion sample fields as plain attributes."""
from types import SimpleNamespace

import numpy as np


def deck_sample(position=(0, 0, 0), orientation_rpy=(0, 0, 0), linear_velocity=(0, 0, 0), angular_velocity=(0, 0, 0),
                linear_acceleration=(0, 0, 0), angular_acceleration=(0, 0, 0)):
    """One deck sample (world frame), every field a float array of shape (3,)."""
    return SimpleNamespace(**{k: np.array(v, dtype=float) for k, v in locals().items()})


def random_deck(rng):
    """A deck sample with sea-state-like magnitudes (tilts to 0.5 rad, rates to 1 rad/s)."""
    return deck_sample(position=rng.normal(size=3) * 2.0, orientation_rpy=rng.uniform(-0.5, 0.5, 3),
                       linear_velocity=rng.normal(size=3), angular_velocity=rng.normal(size=3) * 0.5,
                       linear_acceleration=rng.normal(size=3) * 3.0, angular_acceleration=rng.normal(size=3) * 0.5)
