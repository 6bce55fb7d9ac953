"""What to cite for a result: the tool, the paper, and each method a scenario or an output folder
used, as BibTeX (``fuzzadapt cite [SCENARIO|DIR]``): the paper's controllers, the Nussbaum gain,
the fuzzy systems, the actuator models, the robust modifications, the baselines (PID, computed
torque, sliding mode), the estimators (high-gain observer, Levant's differentiator, the filtered
derivative), CMA-ES, Adam and Optuna, Latin hypercube draws and the paired tests.

:data:`REFERENCES` holds each key's BibTeX entry once. What calls for which keys is declared where
each choice is declared, so that it cannot drift from the options: a scenario's kinds by their
entries in :mod:`fuzzadapt.config.registry` (``Kind(..., cite=...)``), its options by their fields
(``Field(..., json_schema_extra={"cite": ...})`` in :mod:`fuzzadapt.config.schema`), collected by
:func:`fuzzadapt.config.registry.citations`; the methods of campaigns, tunings and reports, read
from a folder, in :data:`METHODS`. :func:`uses` joins them: a ``(path, value)`` -> the keys it calls
for, the value ``"*"`` matching any value that turns the option on (not 0, not false, not inf:
``controller.modifications.deadzone = 0.01``). tests/test_citations.py walks every kind and option.

What is read (text from a file is data, never run): a scenario (a shipped name or a file, its
base chain merged) as ``(path, value)`` pairs of its tables; in a folder, every
``*.resolved.toml`` and ``tuned.toml`` (scenarios), ``compare.json`` or else ``sweep.json`` (a
comparison, campaign or study: its bases, its cases' or controllers' bases and values, its grid
values, Latin hypercube draws, a comparison's tuning and paired tests),
``trials.parquet`` (a tuning: CMA-ES or Adam, trials in Optuna) and ``validation.parquet`` or a
``compare``/``tune`` report (the paired tests: Wilcoxon, McNemar).

The paper's authors and title are those of the text in the project's ``shared/paper``; its
journal, volume, number, pages and year are the publisher's record (Information Sciences, 2010),
which that text does not carry.
"""

import json
import math
from pathlib import Path

from ..errors import ConfigError

__all__ = ["REFERENCES", "METHODS", "uses", "tool_entry", "uses_of", "uses_of_scenario", "uses_of_folder", "bibtex",
           "cite_text"]

REFERENCES = {
    "boulkroune2010": ("article", {
        "author": "Boulkroune, A. and M'Saad, M. and Chekireb, H.",
        "title": "Design of a fuzzy adaptive controller for {MIMO} nonlinear time-delay systems with unknown "
                 "actuator nonlinearities and unknown control direction",
        "journal": "Information Sciences", "volume": "180", "number": "24", "pages": "5041--5059", "year": "2010"}),
    "nussbaum1983": ("article", {
        "author": "Nussbaum, Roger D.", "title": "Some remarks on a conjecture in parameter adaptive control",
        "journal": "Systems \\& Control Letters", "volume": "3", "number": "5", "pages": "243--246", "year": "1983",
        "doi": "10.1016/0167-6911(83)90021-X"}),
    "wang1994": ("book", {
        "author": "Wang, Li-Xin", "title": "Adaptive Fuzzy Systems and Control: Design and Stability Analysis",
        "publisher": "Prentice Hall", "address": "Englewood Cliffs, NJ", "year": "1994"}),
    "tao1994": ("article", {
        "author": "Tao, Gang and Kokotovi{\\'c}, Petar V.", "title": "Adaptive control of plants with unknown dead-zones",
        "journal": "IEEE Transactions on Automatic Control", "volume": "39", "number": "1", "pages": "59--68",
        "year": "1994"}),
    "su2000": ("article", {
        "author": "Su, Chun-Yi and Stepanenko, Yury and Svoboda, Jaroslav and Leung, T. P.",
        "title": "Robust adaptive control of a class of nonlinear systems with unknown backlash-like hysteresis",
        "journal": "IEEE Transactions on Automatic Control", "volume": "45", "number": "12", "pages": "2427--2432",
        "year": "2000"}),
    "polycarpou1996": ("article", {
        "author": "Polycarpou, Marios M. and Ioannou, Petros A.", "title": "A robust adaptive nonlinear control design",
        "journal": "Automatica", "volume": "32", "number": "3", "pages": "423--427", "year": "1996"}),
    "peterson1982": ("article", {
        "author": "Peterson, B. B. and Narendra, K. S.", "title": "Bounded error adaptive control",
        "journal": "IEEE Transactions on Automatic Control", "volume": "27", "number": "6", "pages": "1161--1168",
        "year": "1982"}),
    "ioannou1983": ("book", {
        "author": "Ioannou, Petros A. and Kokotovi{\\'c}, Petar V.", "title": "Adaptive Systems with Reduced Models",
        "series": "Lecture Notes in Control and Information Sciences", "volume": "47", "publisher": "Springer",
        "address": "Berlin", "year": "1983"}),
    "ioannou1996": ("book", {
        "author": "Ioannou, Petros A. and Sun, Jing", "title": "Robust Adaptive Control", "publisher": "Prentice Hall",
        "address": "Upper Saddle River, NJ", "year": "1996"}),
    "slotine1991": ("book", {
        "author": "Slotine, Jean-Jacques E. and Li, Weiping", "title": "Applied Nonlinear Control",
        "publisher": "Prentice Hall", "address": "Englewood Cliffs, NJ", "year": "1991"}),
    "spong2006": ("book", {
        "author": "Spong, Mark W. and Hutchinson, Seth and Vidyasagar, M.", "title": "Robot Modeling and Control",
        "publisher": "Wiley", "address": "Hoboken, NJ", "year": "2006"}),
    "astrom2006": ("book", {
        "author": "{\\AA}str{\\\"o}m, Karl J. and H{\\\"a}gglund, Tore", "title": "Advanced {PID} Control",
        "publisher": "ISA -- The Instrumentation, Systems, and Automation Society",
        "address": "Research Triangle Park, NC", "year": "2006"}),
    "utkin1977": ("article", {
        "author": "Utkin, Vadim I.", "title": "Variable structure systems with sliding modes",
        "journal": "IEEE Transactions on Automatic Control", "volume": "22", "number": "2", "pages": "212--222",
        "year": "1977", "doi": "10.1109/TAC.1977.1101446"}),
    "khalil2014": ("article", {
        "author": "Khalil, Hassan K. and Praly, Laurent", "title": "High-gain observers in nonlinear feedback control",
        "journal": "International Journal of Robust and Nonlinear Control", "volume": "24", "number": "6",
        "pages": "993--1015", "year": "2014"}),
    "esfandiari1992": ("article", {
        "author": "Esfandiari, F. and Khalil, H. K.", "title": "Output feedback stabilization of fully linearizable systems",
        "journal": "International Journal of Control", "volume": "56", "number": "5", "pages": "1007--1037",
        "year": "1992"}),
    "levant2003": ("article", {
        "author": "Levant, Arie", "title": "Higher-order sliding modes, differentiation and output-feedback control",
        "journal": "International Journal of Control", "volume": "76", "number": "9--10", "pages": "924--941",
        "year": "2003"}),
    "brogliato2020": ("article", {
        "author": "Brogliato, Bernard and Polyakov, Andrey and Efimov, Denis",
        "title": "The implicit discretization of the supertwisting sliding-mode control algorithm",
        "journal": "IEEE Transactions on Automatic Control", "volume": "65", "number": "8", "pages": "3707--3713",
        "year": "2020"}),
    "franklin1998": ("book", {
        "author": "Franklin, Gene F. and Powell, J. David and Workman, Michael L.",
        "title": "Digital Control of Dynamic Systems", "edition": "3rd", "publisher": "Addison-Wesley",
        "address": "Menlo Park, CA", "year": "1998"}),
    "middleton1988": ("article", {
        "author": "Middleton, Richard H. and Goodwin, Graham C. and Hill, David J. and Mayne, David Q.",
        "title": "Design issues in adaptive control", "journal": "IEEE Transactions on Automatic Control",
        "volume": "33", "number": "1", "pages": "50--58", "year": "1988"}),
    "morse1992": ("article", {
        "author": "Morse, A. Stephen and Mayne, David Q. and Goodwin, Graham C.",
        "title": "Applications of hysteresis switching in parameter adaptive control",
        "journal": "IEEE Transactions on Automatic Control", "volume": "37", "number": "9", "pages": "1343--1354",
        "year": "1992"}),
    "fu1986": ("article", {
        "author": "Fu, Minyue and Barmish, B. Ross",
        "title": "Adaptive stabilization of linear systems via switching control",
        "journal": "IEEE Transactions on Automatic Control", "volume": "31", "number": "12", "pages": "1097--1103",
        "year": "1986"}),
    "hespanha2003": ("article", {
        "author": "Hespanha, Jo{\\~a}o P. and Liberzon, Daniel and Morse, A. Stephen",
        "title": "Hysteresis-based switching algorithms for supervisory control of uncertain systems",
        "journal": "Automatica", "volume": "39", "number": "2", "pages": "263--272", "year": "2003"}),
    "astrom1989": ("inproceedings", {
        "author": "{\\AA}str{\\\"o}m, Karl J. and Rundqwist, Lars", "title": "Integrator windup and how to avoid it",
        "booktitle": "Proceedings of the 1989 American Control Conference", "pages": "1693--1698", "year": "1989"}),
    "karason1994": ("article", {
        "author": "Karason, S. P. and Annaswamy, A. M.",
        "title": "Adaptive control in the presence of input constraints",
        "journal": "IEEE Transactions on Automatic Control", "volume": "39", "number": "11", "pages": "2325--2330",
        "year": "1994"}),
    "farrell2009": ("article", {
        "author": "Farrell, Jay A. and Polycarpou, Marios and Sharma, Manu and Dong, Wenjie",
        "title": "Command filtered backstepping", "journal": "IEEE Transactions on Automatic Control",
        "volume": "54", "number": "6", "pages": "1391--1395", "year": "2009", "doi": "10.1109/TAC.2009.2015562"}),
    "plestan2010": ("article", {
        "author": "Plestan, Franck and Shtessel, Yuri and Br{\\'e}geault, Vincent and Poznyak, Alexander",
        "title": "New methodologies for adaptive sliding mode control", "journal": "International Journal of Control",
        "volume": "83", "number": "9", "pages": "1907--1919", "year": "2010", "doi": "10.1080/00207179.2010.501385"}),
    "hansen2016": ("misc", {
        "author": "Hansen, Nikolaus", "title": "The {CMA} Evolution Strategy: A Tutorial", "year": "2016",
        "eprint": "1604.00772", "archiveprefix": "arXiv", "primaryclass": "cs.LG"}),
    "hansen2001": ("article", {
        "author": "Hansen, Nikolaus and Ostermeier, Andreas",
        "title": "Completely Derandomized Self-Adaptation in Evolution Strategies", "journal": "Evolutionary Computation",
        "volume": "9", "number": "2", "pages": "159--195", "year": "2001", "doi": "10.1162/106365601750190398"}),
    "kingma2015": ("inproceedings", {
        "author": "Kingma, Diederik P. and Ba, Jimmy", "title": "Adam: A Method for Stochastic Optimization",
        "booktitle": "3rd International Conference on Learning Representations ({ICLR})", "year": "2015",
        "eprint": "1412.6980", "archiveprefix": "arXiv"}),
    "akiba2019": ("inproceedings", {
        "author": "Akiba, Takuya and Sano, Shotaro and Yanase, Toshihiko and Ohta, Takeru and Koyama, Masanori",
        "title": "Optuna: A Next-generation Hyperparameter Optimization Framework",
        "booktitle": "Proceedings of the 25th {ACM} {SIGKDD} International Conference on Knowledge Discovery \\& "
                     "Data Mining", "pages": "2623--2631", "year": "2019", "doi": "10.1145/3292500.3330701"}),
    "mckay1979": ("article", {
        "author": "McKay, M. D. and Beckman, R. J. and Conover, W. J.",
        "title": "A Comparison of Three Methods for Selecting Values of Input Variables in the Analysis of Output "
                 "from a Computer Code", "journal": "Technometrics", "volume": "21", "number": "2",
        "pages": "239--245", "year": "1979"}),
    "wilcoxon1945": ("article", {
        "author": "Wilcoxon, Frank", "title": "Individual Comparisons by Ranking Methods",
        "journal": "Biometrics Bulletin", "volume": "1", "number": "6", "pages": "80--83", "year": "1945"}),
    "mcnemar1947": ("article", {
        "author": "McNemar, Quinn",
        "title": "Note on the sampling error of the difference between correlated proportions or percentages",
        "journal": "Psychometrika", "volume": "12", "number": "2", "pages": "153--157", "year": "1947"}),
}
"""Every reference ``fuzzadapt cite`` can print: key -> (BibTeX entry type, fields)."""

METHODS = {
    ("random.method", "lhs"): ("mckay1979",),
    ("tune.method", "cmaes"): ("hansen2016", "hansen2001", "akiba2019"),
    ("tune.method", "gradient"): ("kingma2015", "akiba2019"),
    ("report", "paired"): ("wilcoxon1945", "mcnemar1947"),
}
"""What the methods of a campaign (its draws), a tuning and a report (the paired tests) call for,
read from an output folder: ``(path, value)`` -> keys."""


def uses():
    """``(path, value)`` -> keys (``"*"``: any value that is on): the scenario's kinds and options
    as each declares them (:func:`fuzzadapt.config.registry.citations`, the kinds registered now
    included) and :data:`METHODS`."""
    from ..config.registry import citations

    return citations() | METHODS


def _on(value):
    if isinstance(value, (list, tuple)):
        return any(_on(v) for v in value)
    if value is None or value is False or value == "":
        return False
    if isinstance(value, (int, float)):
        return value != 0 and not math.isinf(value)
    return True


def _flat(data, prefix=""):
    """The ``(path, value)`` pairs of nested tables (lists of tables are not walked into)."""
    for key, value in data.items():
        path = f"{prefix}{key}"
        if isinstance(value, dict):
            yield from _flat(value, path + ".")
        else:
            yield path, value


def _clean(path):
    return "".join(str(path).split()).replace('"', "").replace("'", "")


def uses_of(pairs):
    """``{key: [why, ...]}`` for ``(path, value)`` pairs, in the order of :data:`REFERENCES`."""
    found, table = {}, uses()
    for path, value in pairs:
        path = _clean(path)
        keys = table.get((path, value)) if isinstance(value, (str, int, float, bool)) else None
        if keys is None and _on(value):
            keys = table.get((path, "*"))
        why = f"{path} = {value}"
        for key in keys or ():
            found.setdefault(key, [])
            if why not in found[key]:
                found[key].append(why)
    return {k: found[k] for k in REFERENCES if k in found}


def uses_of_scenario(source):
    """The ``(path, value)`` pairs of a scenario (a shipped name or a file, its base chain merged)."""
    from ..config.base import resolved_data

    data, _ = resolved_data(source)
    return list(_flat(data))


def _case_pairs(spec, folder):
    """The pairs of a campaign's or a comparison's spec: its bases (the spec's, each case's or
    controller's), their ``set`` values, the grid values, the draws' method, a ``[tune]``."""
    pairs = []
    cases = [c for c in (spec.get("cases") or []) + (spec.get("controllers") or []) if isinstance(c, dict)]
    bases = [spec.get("base")] + [c.get("base") for c in cases]
    for base in dict.fromkeys(b for b in bases if isinstance(b, str)):
        candidate = folder / base if not Path(base).is_absolute() else Path(base)
        try:
            pairs += uses_of_scenario(str(candidate) if candidate.is_file() else base)
        except ConfigError:
            pass  # a base that is no longer where the spec said: its other entries still count
    for path, values in (spec.get("grid") or {}).items():
        pairs += [(path, v) for v in (values if isinstance(values, list) else [values])]
    for case in cases:
        if isinstance(case.get("set"), dict):
            pairs += list(_flat(case["set"]))
    random = spec.get("random")
    if isinstance(random, dict):
        pairs.append(("random.method", random.get("method", "lhs")))
    if isinstance(spec.get("tune"), dict):
        pairs.append(("tune.method", spec["tune"].get("method", "cmaes")))
    return pairs


def uses_of_folder(folder):
    """The ``(path, value)`` pairs of an output folder (module docstring); a ConfigError naming
    the folder when nothing in it says what ran."""
    folder = Path(folder)
    pairs, seen = [], False
    for path in sorted(folder.glob("*.resolved.toml")) + sorted(folder.glob("tuned.toml")):
        seen = True
        pairs += uses_of_scenario(str(path))
    for name in ("compare.json", "sweep.json"):  # a comparison's own spec says more than its campaign's
        path = folder / name
        if not path.is_file():
            continue
        seen = True
        try:
            spec = json.loads(path.read_text()).get("spec") or {}
        except (OSError, ValueError, AttributeError) as exc:
            raise ConfigError(f"DIR: `{path}` is not the {name} fuzzadapt writes ({exc})") from None
        pairs += _case_pairs(spec if isinstance(spec, dict) else {}, folder)
        if name == "compare.json":
            pairs.append(("report", "paired"))
            break
    trials = folder / "trials.parquet"
    if trials.is_file():
        seen = True
        import pandas as pd

        try:
            frame = pd.read_parquet(trials)
        except (OSError, ValueError) as exc:
            raise ConfigError(f"DIR: `{trials}` is not a tuning's trials.parquet ({exc})") from None
        methods = frame["method"].dropna().unique().tolist() if "method" in frame.columns else []
        pairs += [("tune.method", m) for m in methods] or [("tune.method", "cmaes")]
    if (folder / "validation.parquet").is_file() or any(folder.glob("compare*.md")) or (folder / "tune.md").is_file():
        seen = True
        pairs.append(("report", "paired"))
    if not seen:
        raise ConfigError(f"DIR: `{folder}` holds no resolved scenario, tuned.toml, sweep.json or trials.parquet "
                          "to say what ran")
    return pairs


def tool_entry():
    """The BibTeX fields of fuzzadapt itself (its version from the installed package; the same
    title and authors as ``CITATION.cff``)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        own = version("fuzzadapt")
    except PackageNotFoundError:
        own = None
    fields = {"author": "{The fuzzadapt developers}", "title": TOOL_TITLE.replace("MIMO", "{MIMO}"),
              "note": "Python package" + (f", version {own}" if own else "")}
    if own:
        fields["version"] = own
    return "misc", fields


#: The tool's title, as in ``CITATION.cff``.
TOOL_TITLE = ("fuzzadapt: fuzzy adaptive control of MIMO nonlinear time-delay systems with unknown dead-zone or "
              "backlash and unknown control direction")


def bibtex(key, kind, fields):
    """One BibTeX entry."""
    body = ",\n".join(f"  {name} = {{{value}}}" for name, value in fields.items())
    return f"@{kind}{{{key},\n{body}\n}}"


def cite_text(source=None):
    """The BibTeX ``fuzzadapt cite`` prints: the tool, the paper, then every method ``source``
    (None, a scenario, or an output folder) used, each once, with a comment saying why."""
    if source is None:
        pairs, what = [], "the tool and the paper"
    elif Path(source).is_dir():
        pairs, what = uses_of_folder(source), f"the tool, the paper and the methods of the folder {source}"
    else:
        pairs, what = uses_of_scenario(source), f"the tool, the paper and the methods of {source}"
    uses = uses_of(pairs)
    uses.setdefault("boulkroune2010", []).insert(0, "the paper fuzzadapt implements")
    blocks = [f"% fuzzadapt cite: {what}", "", "% the tool", bibtex("fuzzadapt", *tool_entry())]
    for key in ["boulkroune2010"] + [k for k in uses if k != "boulkroune2010"]:
        kind, fields = REFERENCES[key]
        blocks += ["", f"% for: {'; '.join(uses[key])}", bibtex(key, kind, fields)]
    return "\n".join(blocks) + "\n"
