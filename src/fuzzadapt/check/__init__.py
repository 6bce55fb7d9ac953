"""``fuzzadapt check``: the paper's assumptions that can be checked numerically, each with a verdict
and its evidence, over the fuzzy systems' domain.

The checks, in the order they are reported (each a :class:`CheckResult`):

``reference`` (Assumption 1)
    ``y_di`` and its derivatives up to ``r_i`` (eq. 19, by nested ``jax.jvp``) on a grid over
    ``[0, t_final]`` are finite; the evidence gives ``max |y_d^(j)|`` per order (the bound of the
    compact set Omega_xd).
``decomposition`` (eq. 21, Assumption 2)
    The actuator has the decomposition ``u_i = b_ii v_i + d_i(v_i)`` with ``b_ii > 0`` and
    ``|d_i| <= d_i*`` finite. A dead-zone (79) has it only with equal slopes ``m_r = m_l`` on each
    channel (otherwise ``u - b v`` is unbounded for every constant b); then ``b_ii = m_i``. The
    backlash-like hysteresis (80) has ``b_ii = c_i``.
``lemma1`` (Lemma 1, eq. 23; Assumption 3(a) for controller 1, 5(a) for controller 2)
    At every sampled state every leading principal minor ``Delta_k`` of ``G(x)`` is finite and
    non-zero and has the same sign as at the other samples, so that D of (23) is one constant
    matrix; the evidence gives D, the smallest ``|Delta_k|`` found for each k and the state where.
    Assumptions 3(a)/5(a) ask G "positive-definite or negative-definite": read (as in
    docs/paper-notes.md, "Control direction") as ``D = I`` or ``D = -I``, which the single Nussbaum
    gain of (38) and (63) needs (one sign g = d_ii in (42) and (69)). The known-direction controller
    (Remark 4) needs instead that its ``direction`` be D; an open-loop input needs neither. A mixed D
    (one input reversed) fails unless the controller's direction search represents it (the
    switching searches per channel or over the 2^p patterns, :mod:`fuzzadapt.controllers.search`):
    then it passes, said to be beyond the paper's analysis.
``direction-patterns`` (Lemma 1, eq. 23: D = diag(d_i), d_i = +-1), advisory
    "WARN" when the direction search covers fewer of the 2^p sign patterns of D than there are (the
    paper's N(zeta) and the scalar switching search are one gain for all channels: D = +-I only),
    so a plant with one input wired the other way is out of its reach; "N/A" without a search.
``highest-derivative`` (Assumptions 3(c), 5(c))
    ``dG/dx`` by ``jax.jacfwd`` at the same samples: the columns of the highest derivative of each
    chain, ``y_k^(r_k - 1)`` (state entry ``offset_k + r_k - 1``), must vanish; fails when the
    largest ``|dg_ij/dy_k^(r_k - 1)|`` found exceeds :data:`DERIVATIVE_TOL`.
``equal-slopes`` (Assumption 4, controller 1 only)
    ``b_11 = ... = b_pp`` (relative tolerance :data:`SLOPE_RTOL`), needed by controller 1
    (38)-(41) and its known-direction form (49)-(51) so that ``B^-1 G_1`` stays symmetric (Section
    3.1). Controller 2 (63)-(68) does not need it (Section 3.2 removes it; Lemma 2): "N/A", and the
    evidence says whether the slopes are equal.
``delays`` (Assumption 8)
    For a delayed plant: ``tau_i(t) >= 0`` and ``tau_i'(t) < 1`` (by ``jax.jvp``) on a grid over
    ``[0, t_final]``; the evidence gives the extremes and where they occur. A delay-free plant: "N/A".
``coverage`` (the compact sets Omega_z of the fuzzy approximations, eq. 34)
    A short closed-loop run (``run_seconds``, at the scenario's dt); for each input of each fuzzy
    system (``fuzzy[i]``: theta_i^T psi_i; ``rho_fuzzy[i]``: W_i^T phi_i), the fraction of recorded
    samples that lay outside its interval ``[lo, hi]``. Advisory: "WARN" when some input left its
    interval (the universal approximation holds on the interval only; outside it the memberships
    saturate), "PASS" when none did. A run that diverges is also a "WARN", with the divergence
    message and the coverage up to it: divergence is the controller's outcome, not a failed
    assumption (with the paper's laws the ``-reversed`` scenarios diverge within 2 s although every
    assumption holds: docs/robustness.md), and ``fuzzadapt run`` already exits 1 for it. So this
    check never fails. ``run_seconds = 0`` skips it ("N/A"), as does a loop that cannot be simulated.
``sampling`` (the sample period)
    "WARN" when dt leaves fewer than 100 samples over the horizon or fewer than 20 per shortest
    period of the reference (:mod:`.sampling` defines the thresholds; ``fuzzadapt run`` prints the
    same warning), "PASS" otherwise. Advisory: it never fails.
``estimator`` (the estimator against the sample rate; only for a loop with an ``[estimator]``)
    "WARN" when the estimator's fastest rate times dt exceeds 0.5 (:mod:`.estimation` defines the
    rates; ``fuzzadapt run`` prints the same warning), "PASS" otherwise. Advisory.
``nussbaum-range`` (Section 2.3)
    For a controller with a Nussbaum gain: "WARN" when N(zeta) has one sign only on the zeta
    interval the projection ``zeta_limit`` and the divergence bound allow, or on ``[zeta0, L]``
    where zeta lives while the robust terms dominate (:mod:`.nussbaum_range`; ``fuzzadapt run``
    prints the same warning), "PASS" with N's range, "N/A" without a Nussbaum gain. Advisory.

What a check needs of the controller it reads from the controller's protocol
(:class:`~fuzzadapt.protocols.Controller`): ``family`` (which assumptions are numbered 3 or 5, and
whether Assumption 4 applies), ``has_nussbaum`` (D = I or -I), ``known_direction()`` and
``fuzzy_systems()`` (the domain and the coverage), so a new controller kind needs no change here.

The domain: the box of the intervals of the state inputs ``x<k>`` of every fuzzy system (the
hull where several systems give one state different intervals); a state no fuzzy system takes is
given the hull of the others' intervals (or :data:`DEFAULT_BOX` if no system takes a state), and
the evidence says so. ``samples`` states are drawn uniformly in it (seeded), and x0 is added.

Verdicts: ``PASS``, ``FAIL``, ``N/A`` (does not apply; never a failure), ``WARN`` (advisory).
:func:`check_command` returns exit code 0 when nothing fails, 1 otherwise.

The modules, by job: :mod:`.results` (the result, the verdicts, text and JSON), :mod:`.domain`
(the fuzzy domain and its samples), :mod:`.assumptions` (the checks of the plant, the actuator,
the reference and the delays), :mod:`.coverage`, :mod:`.commands` (the run's commands against u_max), :mod:`.sampling`, :mod:`.estimation`, :mod:`.nussbaum_range` (N's
signs on the zeta interval), :mod:`.command` (all checks
of a loop or a scenario, and the command).
"""

from .assumptions import (DERIVATIVE_TOL, SLOPE_RTOL, check_decomposition, check_delays_assumption, check_equal_slopes,
                          check_highest_derivative, check_lemma1, check_reference)
from .command import DEFAULT_RUN_SECONDS, DEFAULT_SAMPLES, MAX_SAMPLES, check_command, check_loop, check_scenario
from .commands import LIMIT_SHARE, check_commands
from .coverage import check_coverage
from .estimation import MAX_RATE_DT, check_estimator, estimator_warning
from .domain import DEFAULT_BOX, sample_states, state_domain
from .results import FAIL, NA, PASS, WARN, CheckResult, failures, format_text, summary, to_json
from .nussbaum_range import check_nussbaum_range, nussbaum_range, nussbaum_warning
from .sampling import MIN_SAMPLES, MIN_SAMPLES_PER_PERIOD, check_sampling, sampling_warning, shortest_period

__all__ = ["CheckResult", "check_loop", "check_scenario", "check_command", "format_text", "to_json", "summary",
           "failures", "state_domain", "sample_states", "check_reference", "check_decomposition", "check_lemma1",
           "check_highest_derivative", "check_equal_slopes", "check_delays_assumption", "check_coverage",
           "check_commands", "LIMIT_SHARE",
           "check_sampling", "sampling_warning", "shortest_period", "PASS", "FAIL", "NA", "WARN",
           "DEFAULT_SAMPLES", "DEFAULT_RUN_SECONDS", "MAX_SAMPLES", "DERIVATIVE_TOL", "SLOPE_RTOL", "DEFAULT_BOX",
           "MIN_SAMPLES", "MIN_SAMPLES_PER_PERIOD", "check_nussbaum_range", "nussbaum_range", "nussbaum_warning",
           "check_estimator", "estimator_warning", "MAX_RATE_DT"]
