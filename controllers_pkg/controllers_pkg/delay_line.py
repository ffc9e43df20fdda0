"""A ring buffer of vector samples whose past windows are read back contiguously.

Each sample is stored twice, at slot i and i + capacity, so any window of up to
`capacity` consecutive samples is one contiguous slice (no copy, no wrap handling on the
read path). Samples never written read as zero: a memory that starts empty.
"""

import numpy as np


class DelayLine:
    """The last `capacity` samples of a signal of `width` components."""

    def __init__(self, capacity, width):
        self.capacity = int(capacity)
        self._data = np.zeros((2 * self.capacity, width))
        self.count = 0  # samples pushed so far; the newest has index count - 1

    def push(self, value):
        slot = self.count % self.capacity
        self._data[slot] = value
        self._data[slot + self.capacity] = value
        self.count += 1

    def window(self, first, length):
        """Samples with indices first … first + length − 1 (shape (length, width)), a view.

        Indices below 0 are the never-written zeros; the window must lie within the
        last `capacity` samples and not beyond the newest.
        """
        if first + length > self.count or first < self.count - self.capacity:
            raise IndexError(
                f"window [{first}, {first + length}) outside the stored samples "
                f"[{self.count - self.capacity}, {self.count})"
            )
        start = first % self.capacity
        return self._data[start : start + length]

    def clear(self):
        self._data[:] = 0.0
        self.count = 0
