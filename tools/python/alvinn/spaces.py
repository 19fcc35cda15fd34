"""Observation and action spaces: gymnasium.spaces objects when gymnasium is importable,
else these descriptors with the same attributes (shape, dtype, low, high, n)."""

import numpy as np

try:  # pragma: no cover - gymnasium is not a Debian 12 package
    from gymnasium import spaces as _gym_spaces
except ImportError:
    _gym_spaces = None


class Box:
    """A box in R^shape (or uint8^shape) with bounds low and high, as gymnasium.spaces.Box."""

    def __init__(self, low, high, shape, dtype):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def sample(self):
        if self.dtype.kind in "ui":
            return self._rng.integers(self.low, self.high, endpoint=True, dtype=self.dtype)
        return self._rng.uniform(self.low, self.high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class Discrete:
    """The integers 0..n-1, as gymnasium.spaces.Discrete."""

    def __init__(self, n):
        self.n = int(n)
        self.shape = ()
        self.dtype = np.dtype(np.int64)
        self.low, self.high = 0, self.n - 1
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)

    def sample(self):
        return int(self._rng.integers(0, self.n))

    def contains(self, x):
        return int(x) == x and 0 <= int(x) < self.n

    def __repr__(self):
        return f"Discrete({self.n})"


class Dict:
    """Named sub-spaces, as gymnasium.spaces.Dict: samples and members are dicts."""

    def __init__(self, spaces):
        self.spaces = dict(spaces)

    def __getitem__(self, key):
        return self.spaces[key]

    def keys(self):
        return self.spaces.keys()

    def seed(self, seed=None):
        for i, s in enumerate(self.spaces.values()):
            s.seed(None if seed is None else int(seed) + i)

    def sample(self):
        return {k: s.sample() for k, s in self.spaces.items()}

    def contains(self, x):
        return (isinstance(x, dict) and x.keys() == self.spaces.keys()
                and all(s.contains(x[k]) for k, s in self.spaces.items()))

    def __repr__(self):
        return "Dict(" + ", ".join(f"{k!r}: {s!r}" for k, s in self.spaces.items()) + ")"


def dict_space(spaces):
    if _gym_spaces is not None:  # pragma: no cover
        return _gym_spaces.Dict(spaces)
    return Dict(spaces)


def box(low, high, shape, dtype):
    if _gym_spaces is not None:  # pragma: no cover
        return _gym_spaces.Box(low=low, high=high, shape=tuple(shape), dtype=dtype)
    return Box(low, high, shape, dtype)


def discrete(n):
    if _gym_spaces is not None:  # pragma: no cover
        return _gym_spaces.Discrete(n)
    return Discrete(n)
