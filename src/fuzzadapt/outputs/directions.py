"""A control direction as a table reports it: one sign for every input (``1``, ``-1``) or one sign
per input (``[1, -1]``, the diagonal of Lemma 1's D of the signed plant), as a hashable key to group
runs by, as JSON writes it and as words."""

import itertools

import numpy as np

__all__ = ["direction_key", "direction_json", "direction_words", "direction_signs", "sign_patterns"]


def direction_key(value):
    """A hashable form of a ``plant.direction`` value as a campaign table holds it: an int for one
    sign, a tuple of ints for a list (a Parquet column gives back an array)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(int(v) for v in value)
    return int(value)


def direction_json(value):
    """A direction as a JSON row holds it: an int for one sign, a list of ints for a list."""
    key = direction_key(value)
    return list(key) if isinstance(key, tuple) else key


def direction_words(value):
    """``"paper"`` / ``"reversed"`` for one sign (the words of the paper's D = I and D = -I), and
    ``"D = I"``, ``"D = -I"`` or ``"D = diag(+1, -1)"`` for a list of signs."""
    key = direction_key(value)
    if isinstance(key, int):
        return "paper" if key > 0 else "reversed"
    if all(s > 0 for s in key):
        return "D = I"
    if all(s < 0 for s in key):
        return "D = -I"
    return "D = diag(" + ", ".join(f"{s:+d}" for s in key) + ")"


def direction_signs(value):
    """A direction in short, as tables and figures label it: ``+`` or ``-`` (one sign for every
    channel), ``+-``, ``-+`` (a sign per channel: D = diag(1, -1), diag(-1, 1))."""
    key = direction_key(value)
    return "".join("+" if s > 0 else "-" for s in ((key,) if isinstance(key, int) else key))


def sign_patterns(p):
    """Every diagonal of D for p inputs, as lists: ``I`` first, then ``-I``, then the mixed ones."""
    every = [list(s) for s in itertools.product((1, -1), repeat=p)]
    plain, reversed_ = [1] * p, [-1] * p
    return [plain, reversed_] + [s for s in every if s not in (plain, reversed_)]
