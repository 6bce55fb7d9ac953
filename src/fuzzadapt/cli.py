"""The ``fuzzadapt`` command line: thin commands over the library.

Exit codes: 0 success; 1 a simulation diverged (reported, outputs still written); 2 bad input
(a one-line message naming the file key or option, no traceback, nothing written).
"""

import functools
import os
import sys
from pathlib import Path

import click

from .errors import ConfigError

__all__ = ["main"]

_BATCH = ("B runs at a time: one vmap of a structure (JAX; CPU or a GPU), or one C call on threads "
          "of this process (--engine c).")


def _bad_input(fn):
    """Turn :class:`ConfigError` into a one-line message and exit code 2."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except ConfigError as exc:
            click.echo(f"fuzzadapt: error: {exc}", err=True)
            sys.exit(2)
    return wrapper


def _figure_options(fn):
    """``--format`` (repeatable, or a comma list) and ``--dpi``: the files of a command's figures
    (checked by :func:`fuzzadapt.outputs.plotting.figure_files` before anything is written)."""
    fn = click.option("--dpi", type=int, default=None, help="Dots per inch of PNG figures (default 110).")(fn)
    return click.option("--format", "formats", multiple=True, metavar="png|pdf|svg",
                        help="Figure file format (repeatable, or a comma list: --format png,pdf,svg; default png).")(fn)


def _positive(ctx, param, value):
    """An option that must be > 0 when given (the message names it as ``--name``)."""
    if value is not None and not value > 0:
        raise click.BadParameter(f"must be > 0, got {value}", param_hint=param.opts[0])
    return value


def _exit(code):
    """End with a command's exit code: nothing more for 0, else ``sys.exit(code)``."""
    if code:
        sys.exit(code)


def _stderr(text):
    click.echo(text, err=True)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="fuzzadapt")
def cli():
    """Fuzzy adaptive control of MIMO nonlinear systems with unknown dead-zone or backlash,
    unknown control direction and state delays (Boulkroune, M'Saad, Chekireb)."""


@cli.command("list")
@_bad_input
def list_cmd():
    """The shipped scenarios, one line each."""
    from .config.command import list_command

    list_command(click.echo)


@cli.command()
@click.argument("scenario")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("results"), show_default=True,
              help="Folder for <name>.csv, <name>.png, <name>.resolved.toml and <name>.manifest.json.")
@click.option("--t-final", type=float, default=None, help="Horizon in seconds (default: the file's).")
@click.option("--dt", type=float, default=None, help="Sample period in seconds (default: the file's).")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Change one scenario value (repeatable): a dotted path, [i] for a list entry, a TOML value, "
                   "e.g. --set controller.gamma1=[100,100] --set plant.x0[0]=0.3.")
@click.option("--figure", type=click.Choice(["auto", "paper", "engineer"]), default="auto", show_default=True,
              help="The figure: the paper's layout, or y, |e|, v and u bands, zeta per output (auto: the paper's "
                   "for a paper scenario).")
@click.option("--force", is_flag=True, help="Replace earlier outputs of the same scenario in --out.")
@click.option("--window", default=None, metavar="T0,T1",
              help="The metrics window in seconds: max|e|, RMS and chattering of the summary line over [T0, T1], "
                   "and the figure drawn over it (default: max|e| over [min(5, T/2), T], the whole run drawn).")
@click.option("--engine", type=click.Choice(["jax", "c"]), default="jax", show_default=True,
              help="The simulation engine: JAX, or the closed loop compiled to C (needs a C compiler; the same "
                   "record, figure and metrics, several times faster; docs/export.md).")
@_figure_options
@_bad_input
def run(scenario, out, t_final, dt, overrides, figure, force, window, formats, dpi, engine):
    """Simulate SCENARIO (a shipped name or a TOML file) and write its CSV, figure, resolved scenario
    and manifest. Before it starts it says which tables came from a base of another plant kind,
    and warns of a sample period too long for the run, a zeta interval on which N(zeta) has one
    sign, or a singular G(x0); after it, whether the control chatters. Every figure it prints
    comes from every sample."""
    from .run.command import run_command

    _exit(run_command(scenario, out, t_final=t_final, dt=dt, overrides=overrides, figure=figure, force=force,
                      window=window, formats=formats, dpi=dpi, engine=engine, echo=click.echo, warn=_stderr))


@cli.command()
@click.argument("scenario")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="Change one scenario value, as for `run`.")
@_bad_input
def show(scenario, overrides):
    """Print SCENARIO resolved (its base chain merged, the --set overrides applied), each value
    with the file and line, or the --set, it comes from."""
    from .config.origins import show_text

    click.echo(show_text(scenario, overrides))


@cli.command("metrics")
@click.option("--docs", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Rewrite this file's generated region `metrics` (docs/metrics.md) instead of printing.")
@_bad_input
def metrics_cmd(docs):
    """Print the reference of every metric a run, a sweep or a tuning reports: its column, formula,
    the samples it reads, its units and how it combines over the outputs (the one definition,
    fuzzadapt.simulation.metric_definitions)."""
    from .outputs.command import metrics_command

    metrics_command(docs, click.echo)


@cli.command("check")
@click.argument("scenario")
@click.option("--samples", type=int, default=5000, show_default=True,
              help="States sampled in the fuzzy systems' domain (x0 is added).")
@click.option("--run", "run_seconds", type=float, default=2.0, show_default=True,
              help="Seconds of closed-loop run for the fuzzy-domain coverage (0 skips it).")
@click.option("--json", "as_json", is_flag=True, help="Print the results as JSON.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE",
              help="Change one scenario value (repeatable), as for `fuzzadapt run`.")
@_bad_input
def check(scenario, samples, run_seconds, as_json, overrides):
    """Check the paper's assumptions numerically for SCENARIO: exit 0 when all hold, 1 when one
    fails (named in the last line)."""
    from .check.command import check_command

    sys.exit(check_command(scenario, samples, run_seconds, as_json, click.echo, overrides=overrides))


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("results"), show_default=True)
@click.option("--only", "only", multiple=True, help="Reproduce only this scenario (repeatable).")
@click.option("--force", is_flag=True, help="Replace the earlier outputs of a reproduction in --out.")
@_figure_options
@_bad_input
def reproduce(out, only, force, formats, dpi):
    """Every paper scenario: CSVs, the paper's figures, resolved scenarios, metrics.json, report.md
    and manifest.json."""
    from .paper.command import reproduce_command

    _exit(reproduce_command(out, only=only, force=force, formats=formats, dpi=dpi, echo=click.echo, log=_stderr))


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("study"), show_default=True)
@click.option("--quick", is_flag=True, help="A small grid over 20 s (under 2 minutes).")
@click.option("--horizon", type=float, default=None, help="Seconds per run (default 120, 20 with --quick).")
@click.option("--workers", type=int, default=None, help="Parallel processes (default: the number of cores).")
@click.option("--docs", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also rewrite the study's generated tables in this Markdown file (docs/robustness.md).")
@click.option("--force", is_flag=True, help="Replace a campaign of another spec (or horizon) in --out.")
@_bad_input
def study(out, quick, horizon, workers, docs, force):
    """Scenario x direction x Nussbaum x robust option x dt over a long horizon (the shipped campaign
    spec `study`): study.md, study.json, outcome-map.png, and the campaign's sweep.parquet. An
    interrupted study resumes: the same command computes only the missing runs."""
    from .studies.command import study_command

    study_command(out, quick=quick, horizon=horizon, workers=workers, docs=docs, force=force, echo=click.echo)


@cli.command("long-runs")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("long-runs"), show_default=True)
@click.option("--horizon", type=float, default=None, help="Seconds per run (default: each file's, 600).")
@click.option("--workers", type=int, default=None, help="Parallel processes (default: the number of cores).")
@click.option("--docs", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also rewrite the generated tables in this Markdown file (docs/robustness.md).")
@_bad_input
def long_runs(out, horizon, workers, docs):
    """Every recommended -robust configuration over its horizon, and paper vs -robust over 10 s:
    long-runs.json and long-runs.md."""
    from .studies.command import long_runs_command

    long_runs_command(out, horizon=horizon, workers=workers, docs=docs, echo=click.echo)


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("recommended"), show_default=True,
              help="One campaign folder per spec (resumed: finished runs are kept).")
@click.option("--batch", type=int, default=64, show_default=True, help="vmap B runs of one structure at a time.")
@click.option("--horizon", type=float, default=None, callback=_positive,
              help="Override the specs' 120 s (a screening; the table says so).")
@click.option("--docs", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Rewrite the `targets-1khz`, `patterns-1khz` and `ablation-1khz` regions of this file "
                   "(docs/robustness.md).")
@_bad_input
def recommended(out, batch, horizon, docs):
    """Judge the 1 kHz recommendations against their targets (inside the fuzzy domain every run
    bounded with late max|e| <= 5e-3, outside >= 90 % bounded): the shipped recommended-* specs
    (64 draws x every sign pattern of D, noise 1e-3) and the screening of each change, on the batched
    engine: recommended.json and recommended.md."""
    from .studies.command import recommended_command

    recommended_command(out, batch=batch, horizon=horizon, docs=docs, echo=click.echo)


@cli.command()
@click.argument("spec")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("sweep"), show_default=True,
              help="Folder for sweep.parquet, sweep.json, sweep.md and its figures.")
@click.option("--workers", type=int, default=None, help="Processes (default: the number of cores; 1: in this process).")
@click.option("--batch", type=int, default=None, help=_BATCH)
@click.option("--dask", default=None, metavar="ADDRESS|local", help="A Dask scheduler (tcp://host:8786) or `local`.")
@click.option("--quick", is_flag=True, help="A small version: 2 values per grid axis, 3 draws, 2 s.")
@click.option("--force", is_flag=True, help="Replace a campaign of another spec in --out.")
@click.option("--plot", default=None, metavar="X,Y", help="The two varied values of the bounded/diverged map.")
@click.option("--engine", type=click.Choice(["jax", "c"]), default="jax", show_default=True,
              help="What computes each run: JAX, or the closed loop compiled to C (needs a C compiler; one build "
                   "per structure in each process; with --batch, B runs per C call on threads).")
@_figure_options
@_bad_input
def sweep(spec, out, workers, batch, dask, quick, force, plot, formats, dpi, engine):
    """Run (or resume) the campaign SPEC (a file or a shipped spec): a table of every run's metrics,
    sweep.md and figures. Re-running the same command computes only the missing runs."""
    from .campaign.command import sweep_command

    sweep_command(spec, out, workers=workers, batch=batch, dask=dask, quick=quick, force=force, plot=plot,
                  formats=formats, dpi=dpi, engine=engine, echo=click.echo)


@cli.command()
@click.argument("spec")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("tune"), show_default=True,
              help="Folder for tuned.toml, tune.md, trials.parquet and (by default) the trial storage tune.db.")
@click.option("--trials", type=int, default=None, help="Trial budget (default: the spec's `trials`, else 64).")
@click.option("--method", type=click.Choice(["cmaes", "gradient"]), default="cmaes", show_default=True,
              help="CMA-ES over the ranges, or Adam on forward-mode gradients through the loop.")
@click.option("--workers", type=int, default=None, help="Processes for CMA-ES (default: the number of cores).")
@click.option("--batch", type=int, default=None, help="CMA-ES's runs: " + _BATCH)
@click.option("--dask", default=None, metavar="ADDRESS|local", help="A Dask scheduler (tcp://host:8786) or `local`.")
@click.option("--storage", default=None, metavar="URL",
              help="Optuna storage for the trials (default sqlite:///OUT/tune.db), e.g. a shared database.")
@click.option("--quick", is_flag=True, help="A small version: 2 s runs, 2 draws, 8 candidates (3 gradient steps).")
@click.option("--force", is_flag=True, help="Replace a tuning of another spec in the storage.")
@click.option("--engine", type=click.Choice(["jax", "c"]), default="jax", show_default=True,
              help="What computes CMA-ES's runs: JAX, or the closed loop compiled to C (needs a C compiler); "
                   "--method gradient is JAX's.")
@_figure_options
@_bad_input
def tune(spec, out, trials, method, workers, batch, dask, storage, quick, force, formats, dpi, engine):
    """Tune the values SPEC names (a file or a shipped spec) over its training conditions, then
    validate on held-out ones: tune.md compares the tuned values with the base on every held-out
    run, per metric and per grid group (medians, per-run ratios, Wilcoxon signed-rank test).
    Re-running the same command continues from the stored trials."""
    from .tune.command import tune_command

    _exit(tune_command(spec, out, trials=trials, method=method, workers=workers, batch=batch, dask=dask,
                       storage=storage, quick=quick, force=force, formats=formats, dpi=dpi, engine=engine,
                       echo=click.echo))


@cli.command()
@click.argument("plant")
@click.option("--dt", type=float, default=1.0e-3, show_default=True, help="Sample period of the controller [s].")
@click.option("--budget", default="3m", show_default=True, help="Tuning budget: 3m, 90s, 180 (seconds).")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("design"), show_default=True,
              help="Folder for designed.toml and design.md.")
@click.option("--docs", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also fill the region design-<name> of this Markdown file (e.g. docs/design.md).")
@click.option("--compare", multiple=True, metavar="SCENARIO",
              help="A hand-tuned configuration (shipped name or file) validated alongside (repeatable).")
@click.option("--directions", multiple=True, metavar="SIGNS",
              help="Design for this sign pattern of D only: +1 or -1 (every channel), or one sign per channel, "
                   "+1,-1 (repeatable). Default: every pattern the controller can represent, whatever the file's "
                   "[plant] direction.")
@click.option("--workers", type=int, default=2, show_default=True, help="Processes of the campaign engine.")
@click.option("--batch", type=int, default=None, help=_BATCH)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the draws and of CMA-ES.")
@click.option("--held-out", type=int, default=None, metavar="N",
              help="Validate on N held-out draws (split over the sign patterns; default 64).")
@click.option("--no-search", "no_search", is_flag=True,
              help="Validate the preset as it is (and the paper's laws, each --compare), without tuning.")
@click.option("--quick", is_flag=True, help="A few short runs and one generation: a first look (and the tests).")
@click.option("--force", is_flag=True, help="Replace an earlier designed.toml / design.md in --out.")
@click.option("--engine", type=click.Choice(["jax", "c"]), default="jax", show_default=True,
              help="The simulation engine of every run: JAX, or the closed loop compiled to C (needs a C compiler; "
                   "the budget is planned on it).")
@_bad_input
def design(plant, dt, budget, out, docs, compare, directions, workers, batch, seed, held_out, no_search, quick, force,
           engine):
    """Design controller 1 for PLANT (a scenario file; [controller] may be left out): check, ranges,
    preset, CMA-ES tuning within the budget, validation on held-out draws (docs/design.md). Exit 1
    when the plant fails the check or no candidate passes validation."""
    from .design.command import design_command

    _exit(design_command(plant, dt=dt, budget=budget, out=out, docs=docs, workers=workers, batch=batch,
                         compare=compare, directions=directions, force=force, quick=quick, seed=seed,
                         echo=click.echo, engine=engine, progress=lambda text: click.echo(text, err=True),
                         held_out=held_out, search=not no_search))


@cli.command()
@click.argument("spec")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("compare"), show_default=True,
              help="Folder for compare.md, compare.png, compare.json, sweep.parquet, tune.db and tuned/.")
@click.option("--workers", type=int, default=None, help="Processes (default: the number of cores; 1: in this process).")
@click.option("--batch", type=int, default=None, help=_BATCH)
@click.option("--dask", default=None, metavar="ADDRESS|local", help="A Dask scheduler (tcp://host:8786) or `local`.")
@click.option("--quick", is_flag=True, help="A small version: 2 values per grid axis, 3 draws, 2 s; tuning as tune --quick.")
@click.option("--force", is_flag=True, help="Replace a comparison of another spec in --out.")
@click.option("--docs", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also rewrite the comparison's generated tables in this Markdown file (docs/compare.md).")
@click.option("--engine", type=click.Choice(["jax", "c"]), default="jax", show_default=True,
              help="The simulation engine of every run: JAX, or the closed loop compiled to C (needs a C compiler).")
@_bad_input
def compare(spec, out, workers, batch, dask, quick, force, docs, engine):
    """Compare the controllers of SPEC (a file or a shipped spec) on the same held-out conditions,
    each first tuned with the same budget when the spec has a [tune] table: compare.md, a figure of
    the distributions, the Parquet table. Re-running the same command computes only what is missing."""
    from .compare.command import compare_command

    compare_command(spec, out, workers=workers, batch=batch, dask=dask, quick=quick, force=force, docs=docs,
                    echo=click.echo, engine=engine)


# --- outputs a paper takes as they are: tables and citations ----------------------------------------

@cli.command("table")
@click.argument("folder", metavar="DIR", type=click.Path(path_type=Path))
@click.option("--latex", "as_latex", is_flag=True, help="Write each table as LaTeX (<name>.tex, booktabs).")
@click.option("--csv", "as_csv", is_flag=True, help="Write each table as CSV (<name>.csv). Neither flag: both.")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for the tables (default DIR/tables).")
@click.option("--force", is_flag=True, help="Replace earlier tables of the same names.")
@_bad_input
def table_cmd(folder, as_latex, as_csv, out, force):
    """The grouped tables of a sweep, study, compare or tune folder DIR, from its Parquet: runs,
    bounded runs and the median of each metric per case and grid point (per configuration and
    group for a tuning's validation), and the paired comparisons (per-run ratios, Wilcoxon)."""
    from .outputs.command import table_command

    table_command(folder, as_latex=as_latex, as_csv=as_csv, out=out, force=force, echo=click.echo)


@cli.command("cite")
@click.argument("source", metavar="[SCENARIO|DIR]", required=False)
@_bad_input
def cite_cmd(source):
    """Print BibTeX for fuzzadapt, the paper it implements, and each method SCENARIO (a shipped
    name or a file) or the output folder DIR used: the Nussbaum gain, the fuzzy systems, the
    actuator models, the robust modifications, the baselines, CMA-ES or Adam, Latin hypercube
    draws, the paired tests."""
    from .outputs.citation import cite_text

    click.echo(cite_text(source), nl=False)


@cli.command("export")
@click.argument("scenario")
@click.option("--c", "c_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for the C99 controller: <prefix>.h, <prefix>.c and <prefix>.manifest.json.")
@click.option("--fmu", "fmu_dir", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Folder for <prefix>.fmu, an FMI 2.0 co-simulation FMU of the controller (needs a C compiler).")
@click.option("--report", is_flag=True, help="Print the sizes, the stack and the MISRA-style rules the C breaks.")
@click.option("--set", "overrides", multiple=True, metavar="KEY=VALUE", help="Change one scenario value, as for `run`.")
@click.option("--prefix", default=None, help="The prefix of the C names (default fa_<scenario>).")
@click.option("--plant", is_flag=True, help="Also export the plant and actuator: one sample period, RK4 (no delay).")
@click.option("--force", is_flag=True, help="Replace earlier exported files in the folder.")
@_bad_input
def export(scenario, c_dir, fmu_dir, report, overrides, prefix, plant, force):
    """Write the controller of SCENARIO as dependency-free C99, translated from the law the
    simulator runs (its jaxpr): params and state structs, init, step (docs/export.md); or as an
    FMU (--fmu); or report on its C (--report). No C compiler is needed to export the C."""
    from .export.command import export_command

    export_command(scenario, c_dir, fmu=fmu_dir, report=report, overrides=overrides, prefix=prefix, plant=plant,
                   force=force, echo=click.echo)


@cli.command("measurement")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("measurement"), show_default=True,
              help="Folder for the campaigns (grid/, targets/, montecarlo/: resumable) and measurement.md.")
@click.option("--docs", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="Also rewrite the generated tables of this Markdown file (docs/measurement.md).")
@click.option("--quick", is_flag=True, help="Each campaign's small version (2 s, 2 values per grid axis, 3 draws).")
@click.option("--workers", type=int, default=None, help="Processes (default: the number of cores; 1: in this process).")
@click.option("--force", is_flag=True, help="Replace campaigns of another spec in --out.")
@_bad_input
def measurement_cmd(out, docs, quick, workers, force):
    """The rig study of docs/measurement.md: full state against each estimator at 1 and
    10 kHz, both directions, encoder resolutions and noise levels; the rig configurations against
    their full-state bases over 120 s; the robot rig's Monte-Carlo. Re-running the same command
    computes only the missing runs."""
    from .studies.measurement import measurement_command

    measurement_command(out, docs=docs, quick=quick, workers=workers, force=force, echo=click.echo)


def use_jax_cache(environ=os.environ):
    """JAX's persistent compilation cache for the command and the worker processes it starts (issue
    32): ``$JAX_COMPILATION_CACHE_DIR`` where set, else ``~/.cache/fuzzadapt/jax``, so that a second
    ``fuzzadapt run`` of a structure loads its loop instead of compiling it; off with
    ``FUZZADAPT_JAX_CACHE=0``. Set in the environment before JAX is imported (every command imports
    it lazily), which is where JAX and the workers read it. Every compilation is kept
    (``JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS=0``; JAX's default keeps only those over 1 s):
    the ~75 small programs of eager JAX around a run (its first state, its metrics) each compile in
    about 20 ms, 1.5 s a command, which a second run then loads in 0.2 s (measured on
    ``run robot-deadzone-robust --engine c``)."""
    if environ.get("FUZZADAPT_JAX_CACHE", "1") == "0":
        return None
    environ.setdefault("JAX_PERSISTENT_CACHE_MIN_COMPILE_TIME_SECS", "0")
    return environ.setdefault("JAX_COMPILATION_CACHE_DIR", str(Path.home() / ".cache" / "fuzzadapt" / "jax"))


def main(argv=None):
    """Entry point: click's usage errors become one line on stderr with exit code 2. JAX's persistent
    compilation cache is on (:func:`use_jax_cache`)."""
    use_jax_cache()
    try:
        cli.main(args=argv, prog_name="fuzzadapt", standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("fuzzadapt: aborted", err=True)
        sys.exit(130)
    except click.ClickException as exc:
        click.echo(f"fuzzadapt: error: {exc.format_message()}", err=True)
        sys.exit(exc.exit_code)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)


if __name__ == "__main__":  # pragma: no cover
    main()
