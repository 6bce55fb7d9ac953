"""The fuzzy systems' domain over the state, and the states sampled in it (the package docstring)."""

import numpy as np

__all__ = ["DEFAULT_BOX", "fuzzy_systems", "state_domain", "sample_states"]

DEFAULT_BOX = (-2.0, 2.0)  # the paper's state interval (Section 4), when no fuzzy system takes a state


def fuzzy_systems(controller):
    """``[(label, FuzzyApproximator)]`` of the controller's declared fuzzy systems
    (:meth:`~fuzzadapt.protocols.Controller.fuzzy_systems`), labelled by their scenario paths
    (``controller.fuzzy[0]``, ``controller.rho_fuzzy[0]``), indexed from 0 as ``--set`` paths are."""
    return [(f"controller.{label}", approx) for label, approx in controller.fuzzy_systems().items()]


def input_label(kind, j):
    """``"x3"`` for the input ``("x", 2)``: inputs are numbered from 1, as the paper numbers them."""
    return f"{kind}{j + 1}"


def state_domain(controller, n_states):
    """``(lo, hi, notes)``: the box of the fuzzy systems' intervals over the state (package doc)."""
    lo, hi = np.full(n_states, np.inf), np.full(n_states, -np.inf)
    differ = set()
    for _, approx in fuzzy_systems(controller):
        a_lo, a_hi = np.asarray(approx.basis.lo, dtype=float), np.asarray(approx.basis.hi, dtype=float)
        for m, (kind, j) in enumerate(approx.inputs):
            if kind != "x":
                continue
            if np.isfinite(lo[j]) and (lo[j] != a_lo[m] or hi[j] != a_hi[m]):
                differ.add(j)
            lo[j], hi[j] = min(lo[j], a_lo[m]), max(hi[j], a_hi[m])
    used = np.isfinite(lo)
    notes = []
    if differ:
        notes.append("fuzzy systems give " + ", ".join(f"x{j + 1}" for j in sorted(differ))
                     + " different intervals: their hull is used")
    if not used.all():
        missing = ", ".join(f"x{j + 1}" for j in np.flatnonzero(~used))
        if used.any():
            fill = (float(lo[used].min()), float(hi[used].max()))
            notes.append(f"{missing} not a fuzzy input: the hull of the other intervals {list(fill)} is used")
        else:
            fill = DEFAULT_BOX
            notes.append(f"{missing} not a fuzzy input: the default box {list(fill)} is used")
        lo[~used], hi[~used] = fill
    return lo, hi, notes


def sample_states(lo, hi, x0, samples, seed):
    """``x0`` followed by ``samples`` states drawn uniformly in the box ``[lo, hi]``: ``(samples + 1, n)``."""
    rng = np.random.default_rng(seed)
    X = lo + (hi - lo) * rng.random((samples, lo.size))
    return np.vstack([np.asarray(x0, dtype=float)[None, :], X])
