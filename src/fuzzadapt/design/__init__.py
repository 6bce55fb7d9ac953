"""``fuzzadapt design PLANT.toml``: a working controller for a new plant, from the plant alone (issue 21).

The design is the existing layers in a row (docs/design.md):

1. **check** (:mod:`fuzzadapt.check`): the paper's assumptions on the plant with the preset's
   controller; a failed check (Lemma 1, ...) stops the design with the verdicts;
2. **scales and preset** (:mod:`fuzzadapt.config.presets`): the fuzzy domains from the reference
   and the expected state ranges, the gains from the input-gain bounds, the widths and dead-zones
   from the sample rate and the noise; the preset is ``robust`` at 10 kHz and faster, else
   ``rig-1khz`` for positions only, ``smooth-1khz`` where ``u_max`` bounds the actuator and
   ``recommended-1khz`` otherwise (:func:`~.inputs.preset_for`), unless the file names one;
3. **ranges**: a run of the preset in each direction; a fuzzy interval the states or the controls
   left is widened to hold them;
4. **tuning** (:mod:`fuzzadapt.tune.cma` on the campaign engine): gamma1, k1, lambda, the robust
   width and gamma0 (those the file does not fix) by CMA-ES within the budget, over the control
   directions: every sign pattern of D the controller can represent (D = +-I for one N(zeta),
   all 2^p where the search has a sign per channel, :func:`~.inputs.design_directions`), or those
   ``--directions`` gives (the file's own ``[plant] direction`` is the simulated plant's, not
   knowledge the controller has: it does not restrict the design), Latin-hypercube draws of
   the initial state around the reference and of every ``params`` entry written with a range
   (``m = { value = 1.39, range = [1.2, 1.6] }``), with the file's conditions, measurement,
   estimator and limits as they are;
5. **validation** on held-out draws of the same boxes: the tuned candidate, the preset, the
   paper's laws (the ``paper`` preset) and each ``--compare`` configuration; of the tuned
   candidate and the preset, those that keep 95 % of the runs bounded with the median run off the
   actuator's limit pass (the tuned one only within 2x of the preset's late error, in every sign
   pattern), and the one with the lower median of the search's own cost on the held-out runs is
   chosen; if neither passes, the design fails.

Modules: :mod:`.inputs` (options, the plant file, ranges), :mod:`.search` (conditions, cost,
budgeted CMA-ES), :mod:`.core` (:func:`design`), :mod:`.outputs` (``designed.toml``,
``design.md``, the ``--docs`` region), :mod:`.command` (the CLI's work).
"""

from .core import Design, DesignRejected, NoCandidatePasses, Settings, chosen_tables, design
from .inputs import parse_budget

__all__ = ["design", "Design", "DesignRejected", "NoCandidatePasses", "Settings", "chosen_tables", "parse_budget"]
