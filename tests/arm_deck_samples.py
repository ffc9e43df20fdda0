"""Deck samples for the arm and simulator tests (ship_motion_pkg's DeckSample, world frame)."""

import numpy as np
from ship_motion_pkg.deck_motion import DeckSample


def deck_sample(
    position=(0, 0, 0),
    orientation_rpy=(0, 0, 0),
    linear_velocity=(0, 0, 0),
    angular_velocity=(0, 0, 0),
    linear_acceleration=(0, 0, 0),
    angular_acceleration=(0, 0, 0),
):
    """One DeckSample, every field a float array of shape (3,); unnamed fields zero."""
    return DeckSample(**{k: np.array(v, dtype=float) for k, v in locals().items()})


def random_deck(rng):
    """A deck sample with sea-state-like magnitudes (tilts to 0.5 rad, rates to 1 rad/s)."""
    return deck_sample(
        position=rng.normal(size=3) * 2.0,
        orientation_rpy=rng.uniform(-0.5, 0.5, 3),
        linear_velocity=rng.normal(size=3),
        angular_velocity=rng.normal(size=3) * 0.5,
        linear_acceleration=rng.normal(size=3) * 3.0,
        angular_acceleration=rng.normal(size=3) * 0.5,
    )
