"""The budget of ``fuzzadapt design`` as the whole command's wall time (issue 34), planned from runs
measured on this machine before the search starts.

:func:`~.core.design` measures two figures on the preset's ranges runs (:func:`~.core._ranges`):
the wall time of a compiled closed-loop sample of one run (the first range run timed a second
time, compiled) and the time of one compilation (the first run's wall less the compiled one's).
A :class:`Plan` turns them into the time of each phase: the preset's training runs (each sign
pattern of D its own compiled structure, in every worker), one generation of the search
(:data:`~.search.POPULATION` candidates, no new structure), and the validation (every
configuration on every held-out run; the preset's structure is compiled already, the paper's laws
and each ``--compare`` configuration are new). A budget that cannot hold the training runs, one
generation and the validation is refused before any of them runs (:func:`refusal`), with what
each phase needs and what would fit; otherwise the search stops where the validation's share of
the budget begins (:meth:`Plan.validation_s`, re-planned on the measured training runs, times
:data:`VALIDATION_MARGIN`).
"""

import dataclasses

from .search import POPULATION

__all__ = ["Plan", "refusal", "VALIDATION_MARGIN"]

#: the search stops where this many times the planned validation is left of the budget: the planned
#: validation was 99 s against 143 s measured on a loaded machine (a 4-minute design of the small
#: pendulum of tests/test_design.py, 1.16x its budget without the margin)
VALIDATION_MARGIN = 1.25


@dataclasses.dataclass(frozen=True)
class Plan:
    """The measured costs a design plans its phases with.

    ``per_sample_s``: one compiled closed-loop sample of one run [s]; ``compile_s``: one compilation
    of a structure [s]; ``parallel``: runs at once (workers, or 1 for a batch); ``dt``: the sample
    period; ``patterns``: the sign patterns of D designed for (a compiled structure each);
    ``across_horizons``: whether one compilation serves every horizon (the C engine's build) or
    each horizon compiles again (JAX's loop, whose chunk length is static)."""

    per_sample_s: float
    compile_s: float
    parallel: int
    dt: float
    patterns: int
    across_horizons: bool = False

    def runs_s(self, runs, horizon, structures=0):
        """``runs`` runs of ``horizon`` s spread over the workers, plus ``structures`` new compilations
        (each worker compiles each structure it meets, at the same time as the others)."""
        return runs * (horizon / self.dt) * self.per_sample_s / self.parallel + structures * self.compile_s

    def start_s(self, n_train, horizon):
        """The preset's training runs (a structure per pattern)."""
        return self.runs_s(n_train, horizon, self.patterns)

    def generation_s(self, n_train, horizon, screen_runs=0, screen_horizon=0.0):
        """One generation of the search: every candidate on every training run (the candidates'
        gains are values, not structure: nothing compiles), and its best on the long-run screen's
        ``screen_runs`` runs of ``screen_horizon`` s (:func:`~.search.run_search`)."""
        return self.runs_s(POPULATION * n_train, horizon) + self.runs_s(screen_runs, screen_horizon)

    def held_out_that_fit(self, room_s, configs, horizon):
        """The held-out draws (a multiple of :attr:`patterns`, at least one per pattern) whose
        validation fits in ``room_s`` with its compilations, or 0 when not even one per pattern does."""
        builds = self.validation_s(configs, 0, horizon)  # the compilations alone
        per_draw = self.runs_s(configs, horizon)
        n = int(max(room_s - builds, 0.0) // per_draw) if per_draw > 0 else 0
        return n // self.patterns * self.patterns

    def validation_s(self, configs, n_held_out, horizon):
        """Every configuration on every held-out run. The tuned candidate and the preset are one
        structure: it compiles again per pattern for the validation's horizon unless a compilation
        serves every horizon; every other configuration compiles per pattern."""
        others = max(configs - 2, 0) + (0 if self.across_horizons else 1)
        return self.runs_s(configs * n_held_out, horizon, max(others, 1) * self.patterns)


def refusal(budget_s, spent_s, start_s, generation_s, validation_s, engine="jax", held_out=None, preset_alone=None):
    """The ``--budget`` error text when ``spent_s`` plus the three phases exceed the budget, else None
    (on the JAX ``engine`` it offers the C engine too; ``held_out``: ``(draws that fit, draws
    planned)``, offered as ``--held-out`` where fewer draws would fit; ``preset_alone``: the time
    of the design without its search, offered as ``--no-search`` where it fits)."""
    need = spent_s + start_s + generation_s + validation_s
    if need <= budget_s:
        return None
    fewer = ""
    if preset_alone is not None and preset_alone * VALIDATION_MARGIN <= budget_s:
        fewer += f", --no-search (the preset validated as it is: about {preset_alone:.0f} s)"
    if held_out is not None and 0 < held_out[0] < held_out[1]:
        fewer += (f", --held-out {held_out[0]} (a validation on {held_out[0]} held-out draws instead of "
                 f"{held_out[1]} fits this budget)")
    return (f"--budget: {budget_s:g} s cannot hold this design: measured here, the preset's training runs need about "
            f"{start_s:.0f} s, one generation of the search {generation_s:.0f} s and the validation {validation_s:.0f} s "
            f"({need:.0f} s with the {spent_s:.0f} s spent so far). Give --budget {_minutes(need * 1.1)} or more (the "
            f"generations after the first use what is left)"
            + (", --engine c (the loop compiled to C: several times less a sample, docs/campaigns.md)"
               if engine == "jax" else "") + fewer + ", or --quick for a first look on a few short runs")


def _minutes(seconds):
    return f"{seconds / 60:.0f}m" if seconds >= 120 else f"{seconds:.0f}s"
