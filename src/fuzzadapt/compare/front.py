"""Fronts: each controller judged as a family of points (its tunings at several cost weightings, or a
hand family of variants), not as one point whose place depends on one weighting.

Definitions (per controller and *group*, a held-out grid point such as a control direction):

- a *point* is one held-out case of the controller (:class:`~.spec.Point`); its coordinates are the
  medians over the group's kept draws (:func:`~.summary.kept`) of the late max |e| (``max_e``), the
  chattering (``tv``) and the energy (``energy``), lower is better in each; with them its ``kept``
  count and its largest ``max_v``;
- a point is *eligible* when it keeps every draw of the group (and its three medians are finite):
  a point that loses a draw is listed, marked, and never on a front (its medians are over fewer,
  easier draws);
- point ``a`` *dominates* ``b`` when ``a <= b`` in all three medians and ``a < b`` in at least one
  (:func:`dominates`); two equal points do not dominate each other;
- a controller's *front* is its eligible points that no eligible point of the same controller
  dominates (:func:`pareto_front`; equal points are both on it);
- controller A's front *dominates* B's when B's front is not empty and each of its points is
  dominated by some point of A's front (:func:`front_dominance`); otherwise the counts say how many
  of B's front points A dominates, and the reverse. At most one of two fronts dominates the other.
  An empty front (no point kept every draw) is compared with nothing.

For each point dominated, the dominating point nearest to it (the smallest sum of the log ratios of
the three medians, the most cautious claim) is paired with it on the shared draws
(:func:`fuzzadapt.outputs.paired.paired`: median ratio, lower / higher counts, Wilcoxon p) for the
three metrics: the medians say one point is better, the paired test says on how many draws.
"""

import math

import numpy as np

__all__ = ["FRONT_METRICS", "dominates", "pareto_front", "front_dominance", "point_rows", "dominance_rows"]

#: the coordinates of a point, each lower-is-better: the late error, the chattering, the energy
FRONT_METRICS = ("max_e", "tv", "energy")


def dominates(a, b):
    """Whether point ``a`` dominates ``b`` (sequences of the same length, lower is better): ``a_i <=
    b_i`` for every i and ``a_i < b_i`` for some i. False where any value is NaN."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"points of different lengths: {a.size} and {b.size}")
    return bool(np.all(a <= b) and np.any(a < b))


def pareto_front(values, eligible=None):
    """Which of the points ``values`` (a sequence of equal-length sequences) are on the front: a
    list of booleans, True for an eligible point (``eligible``: one boolean per point, default all)
    that no eligible point dominates. Equal points are both on it; no eligible point, no front."""
    values = [tuple(float(x) for x in v) for v in values]
    eligible = [True] * len(values) if eligible is None else [bool(e) for e in eligible]
    if len(eligible) != len(values):
        raise ValueError(f"`eligible` needs one entry per point ({len(values)}), got {len(eligible)}")
    candidates = [i for i, e in enumerate(eligible) if e]
    return [eligible[i] and not any(dominates(values[j], values[i]) for j in candidates if j != i)
            for i in range(len(values))]


def _gap(a, b):
    """How far ``a`` is below ``b``: the sum of the log ratios b_i / a_i (a zero is far)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.log(np.asarray(b, dtype=float)) - np.log(np.asarray(a, dtype=float))
    return float(np.nansum(np.where(np.asarray(a) == np.asarray(b), 0.0, d)))


def front_dominance(front_a, front_b):
    """How front ``front_a`` stands against ``front_b`` (each a sequence of points):
    ``{"dominated": [(i_a, i_b), ...], "count": how many of B's points some point of A dominates,
    "of": len(front_b), "dominates": whether A's front dominates B's}``. For each point ``i_b`` of
    B dominated, ``i_a`` is the dominating point of A nearest to it (:func:`_gap`). An empty front
    dominates nothing and is dominated by nothing."""
    pairs = []
    for ib, b in enumerate(front_b):
        over = [ia for ia, a in enumerate(front_a) if dominates(a, b)]
        if over:
            pairs.append((min(over, key=lambda ia: (_gap(front_a[ia], b), ia)), ib))
    n = len(front_b)
    return {"dominated": pairs, "count": len(pairs), "of": n, "dominates": bool(front_a) and n > 0 and len(pairs) == n}


def _median(x):
    x = np.asarray(x, dtype=float)
    return float(np.median(x)) if x.size else math.nan


def point_rows(frame, points, grid, lost_above=None):
    """One row per point and group (groups in order, points in the spec's order): ``controller``,
    ``point`` (its name), ``label``, ``kind`` (:class:`~.spec.Point`), ``group``, ``grid_index``,
    ``runs``, ``kept``, ``max_e``, ``tv``, ``energy`` (medians over the kept draws; NaN when none),
    ``max_v`` (the largest over the kept draws), ``eligible`` (every draw kept) and ``on_front``
    (:func:`pareto_front` among the controller's points of the group)."""
    from .summary import groups, kept

    rows = []
    for g, text in groups(frame, grid):
        block = []
        for p in points:
            sub = frame[(frame["case"] == p.name) & (frame["grid_index"] == g)]
            if not len(sub):
                continue
            keep = kept(sub, lost_above)
            good = sub[keep]
            row = {"controller": p.controller, "point": p.name, "label": p.label, "kind": p.kind, "group": text,
                   "grid_index": g, "runs": int(len(sub)), "kept": int(keep.sum())}
            row |= {m: _median(good[m]) for m in FRONT_METRICS}
            row["max_v"] = float(np.max(good["max_v"])) if len(good) else math.nan
            row["eligible"] = bool(row["kept"] == row["runs"] and all(math.isfinite(row[m]) for m in FRONT_METRICS))
            block.append(row)
        for name in dict.fromkeys(r["controller"] for r in block):
            mine = [r for r in block if r["controller"] == name]
            for r, on in zip(mine, pareto_front([[r[m] for m in FRONT_METRICS] for r in mine],
                                                [r["eligible"] for r in mine])):
                r["on_front"] = on
        rows += block
    return rows


def dominance_rows(frame, rows, controllers, lost_above=None):
    """One row per group and pair of controllers (``a`` before ``b`` in the spec's order) from the
    :func:`point_rows` ``rows``: ``group``, ``grid_index``, ``a``, ``b``, ``a_front``, ``b_front``
    (the points on each front), ``a_over_b`` and ``b_over_a`` (:func:`front_dominance`: ``count``,
    ``of``, ``dominates``), ``verdict`` (``"a"``, ``"b"``: whose front dominates; ``"neither"``;
    ``"empty"``: a front is empty) and ``pairs``: for each point dominated, ``{"better", "worse",
    "metrics": {metric: Paired fields and verdict}}`` on the draws both kept."""
    from .summary import paired_metrics, shared_draws

    out = []
    for g in dict.fromkeys(r["grid_index"] for r in rows):
        here = [r for r in rows if r["grid_index"] == g]
        fronts = {c: [r for r in here if r["controller"] == c and r.get("on_front")] for c in controllers}
        names = [c for c in controllers if any(r["controller"] == c for r in here)]
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                fa, fb = fronts[a], fronts[b]
                va, vb = ([[r[m] for m in FRONT_METRICS] for r in f] for f in (fa, fb))
                ab, ba = front_dominance(va, vb), front_dominance(vb, va)
                pairs = []
                for better, worse, found in ((fa, fb, ab), (fb, fa, ba)):
                    for ia, ib in found["dominated"]:
                        x, y = shared_draws(frame, better[ia]["point"], worse[ib]["point"], g)
                        pairs.append({"better": better[ia]["point"], "worse": worse[ib]["point"],
                                      "metrics": paired_metrics(x, y, lost_above)})
                verdict = ("empty" if not fa or not fb else "a" if ab["dominates"] else "b" if ba["dominates"]
                           else "neither")
                out.append({"group": here[0]["group"], "grid_index": g, "a": a, "b": b,
                            "a_front": [r["point"] for r in fa], "b_front": [r["point"] for r in fb],
                            "a_over_b": {k: ab[k] for k in ("count", "of", "dominates")},
                            "b_over_a": {k: ba[k] for k in ("count", "of", "dominates")},
                            "verdict": verdict, "pairs": pairs})
    return out

