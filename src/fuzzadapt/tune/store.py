"""The trials of a tuning in Optuna's storage: an SQLite file in the output folder by default, or
any storage URL (``--storage postgresql://...``) so that a tuning can be resumed from, or read on,
another machine.

The storage is the one source of truth. Each evaluated candidate is one Optuna trial, added when
its last condition finishes (a transaction: a killed tuning leaves whole trials only): its tuned
values as the trial's params, its cost as the value (state COMPLETE) or, for a failure, state FAIL
with its reason; the optimiser's bookkeeping (generation and member for CMA-ES, step and gradient
for Adam, the point in the unit box, the penalty) as user attributes. A resumed tuning rebuilds its
optimiser by replaying these trials (:mod:`.cma`, :mod:`.gradient`), so with a fixed seed it
continues exactly as an uninterrupted tuning would have.
"""

import math
import time

from ..errors import ConfigError

__all__ = ["TrialStore", "storage_url"]


def storage_url(out, storage):
    """The storage: ``storage`` as given, or ``sqlite:///OUT/tune.db``."""
    if storage is not None:
        return storage
    return f"sqlite:///{(out / 'tune.db').resolve()}"


class TrialStore:
    """One tuning's trials: the study ``<name>-<method>`` in ``url`` (None: in memory), tagged with
    the spec's digest (``method`` is ``cmaes``, ``gradient``, or either with ``-quick``: a quick
    tuning's trials are another study).

    A study of another spec under that name is refused unless ``force`` (then it is replaced).
    """

    def __init__(self, url, spec, method, force=False):
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        self.spec, self.method = spec, method
        self.name = f"{spec.name}-{method}"
        try:
            storage = optuna.storages.InMemoryStorage() if url is None else optuna.storages.RDBStorage(url)
        except Exception as exc:  # noqa: BLE001 - Optuna raises several kinds for a bad URL
            raise ConfigError(f"--storage: cannot open `{url}` ({type(exc).__name__}: {exc})") from None
        self.storage = storage
        existing = {s.study_name: s for s in optuna.get_all_study_summaries(storage, include_best_trial=False)}
        if self.name in existing:
            digest = existing[self.name].user_attrs.get("spec")
            if digest != spec.digest():
                if not force:
                    raise ConfigError(f"the storage holds a tuning `{self.name}` of another spec ({digest}); "
                                      "use another --out or --storage, or --force to replace it")
                optuna.delete_study(study_name=self.name, storage=storage)
        self.study = optuna.create_study(storage=storage, study_name=self.name, direction="minimize",
                                         load_if_exists=True)
        self.clock = time.perf_counter()
        self.study.set_user_attr("spec", spec.digest())
        self.study.set_user_attr("source", spec.source)

    def records(self):
        """The stored trials (finished ones; a trial is stored whole), in order."""
        import optuna

        states = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL)
        return [t for t in self.study.get_trials(deepcopy=False, states=states)]

    def add(self, values, verdict, attrs):
        """Store one evaluated candidate: ``values`` (``{path: value}``), its :class:`Verdict`, and the
        optimiser's bookkeeping ``attrs`` (JSON-ready)."""
        import optuna

        distributions = {p.path: optuna.distributions.FloatDistribution(p.low, p.high, log=p.log)
                         for p in self.spec.params}
        now = time.perf_counter()
        user = dict(attrs) | {"reason": verdict.reason, "cause": verdict.cause, "n_runs": verdict.n_runs, "n_bounded": verdict.n_bounded,
                              "penalty": None if math.isnan(verdict.penalty) else verdict.penalty,
                              "wall_s": now - self.clock}  # since the previous trial (or the start) of this call
        self.clock = now
        state = optuna.trial.TrialState.COMPLETE if verdict.ok else optuna.trial.TrialState.FAIL
        trial = optuna.trial.create_trial(
            state=state, value=verdict.value if verdict.ok else None,
            params={p.path: min(max(values[p.path], p.low), p.high) for p in self.spec.params},
            distributions=distributions, user_attrs=user)
        self.study.add_trial(trial)

    def wall_s(self):
        """The wall time of the stored trials, summed over every call that computed them."""
        return sum(t.user_attrs.get("wall_s", 0.0) for t in self.records())

    def best(self):
        """The best complete trial, or None."""
        complete = [t for t in self.records() if t.value is not None]
        return min(complete, key=lambda t: (t.value, t.number)) if complete else None

    def frame(self):
        """The trials as a table (one row per trial): number, state, value, each tuned value, reason
        and the optimiser's bookkeeping."""
        import pandas as pd

        rows = []
        for t in self.records():
            row = {"number": t.number, "state": t.state.name, "value": t.value}
            row |= {p.path: t.params.get(p.path) for p in self.spec.params}
            row |= {k: (v if not isinstance(v, list) else str(v)) for k, v in t.user_attrs.items()}
            rows.append(row)
        return pd.DataFrame(rows)

    def importances(self):
        """Optuna's parameter importances (fANOVA) over the complete trials, or {} with fewer than 4."""
        import optuna

        if sum(t.value is not None for t in self.records()) < 4:
            return {}
        try:
            return optuna.importance.get_param_importances(self.study)
        except (ValueError, RuntimeError):
            return {}
