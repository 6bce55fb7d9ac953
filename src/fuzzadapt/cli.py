"""The ``fuzzadapt`` command line: thin commands over the library.

Exit codes: 0 success; 1 a simulation diverged (reported, outputs still written); 2 bad input
(a one-line message naming the file key or option, no traceback, nothing written).
"""

import functools
import json
import sys
from pathlib import Path

import click

from .errors import ConfigError

__all__ = ["main"]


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


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="fuzzadapt")
def cli():
    """Fuzzy adaptive control of MIMO nonlinear systems with unknown dead-zone or backlash,
    unknown control direction and state delays (Boulkroune, M'Saad, Chekireb)."""


@cli.command("list")
@_bad_input
def list_cmd():
    """The shipped scenarios, one line each."""
    from .config import load_scenario, scenario_names

    for name in scenario_names():
        s = load_scenario(name)
        click.echo(f"{name:28s} {s.title}")


def _write_run(scenario, result, out):
    from .plotting import paper_figure, save_figure

    result.to_csv(out / f"{scenario.name}.csv")
    save_figure(paper_figure(result, scenario.title or scenario.name), out / f"{scenario.name}.png")


@cli.command()
@click.argument("scenario")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("results"), show_default=True,
              help="Folder for <name>.csv and <name>.png.")
@click.option("--t-final", type=float, default=None, help="Horizon in seconds (default: the file's).")
@click.option("--dt", type=float, default=None, help="Sample period in seconds (default: the file's).")
@_bad_input
def run(scenario, out, t_final, dt):
    """Simulate SCENARIO (a shipped name or a TOML file) and write its CSV and figure."""
    from .config import load_scenario
    from .metrics import paper_metrics
    from .runner import run_scenario

    if t_final is not None and not t_final > 0:
        raise ConfigError(f"--t-final must be > 0, got {t_final}")
    if dt is not None and not dt > 0:
        raise ConfigError(f"--dt must be > 0, got {dt}")
    spec = load_scenario(scenario)
    result = run_scenario(spec, t_final=t_final, dt=dt)
    _write_run(spec, result, out)
    m = paper_metrics(result, settle=min(5.0, 0.5 * float(result.t[-1])))
    click.echo(f"{spec.name}: {result.message}; max|e| over [{m['window'][0]:g}, end] = {_short(m['max_e'])}, "
               f"max|v| over [0.5, end] = {_short(m['max_v'])}")
    click.echo(f"wrote {out / (spec.name + '.csv')} and {out / (spec.name + '.png')}")
    if not result.success:
        sys.exit(1)


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("results"), show_default=True)
@click.option("--only", "only", multiple=True, help="Reproduce only this scenario (repeatable).")
@_bad_input
def reproduce(out, only):
    """Every paper scenario: CSVs, the paper's figures, metrics.json and report.md."""
    from .config import load_scenario, scenario_names
    from .report import reproduction_metrics, write_metrics, write_report
    from .runner import run_scenario

    paper = [n for n in scenario_names() if load_scenario(n).paper]
    for name in only:
        if name not in paper:
            raise ConfigError(f"--only: `{name}` is not a paper scenario; expected one of {', '.join(paper)}")
    names = list(only) or paper
    specs = {n: load_scenario(n) for n in names}
    runs = {}
    for name, spec in specs.items():
        click.echo(f"running {name} ...", err=True)
        result = run_scenario(spec)
        _write_run(spec, result, out)
        runs[name] = (spec, result)
    metrics = reproduction_metrics(runs)
    from .report import direction_section

    bases = list(runs)
    sections = [direction_section(bases + [f"{n}-reversed" for n in bases if f"{n}-reversed" in scenario_names()])]
    delayed = [n for n, spec in specs.items() if spec.delay is not None]
    if delayed:
        from .sensitivity import delay_sensitivity, sensitivity_section

        click.echo(f"sensitivity of {', '.join(delayed)} to the delays and x(0) ...", err=True)
        rows = delay_sensitivity(delayed)
        metrics["delay_sensitivity"] = rows
        sections.append(sensitivity_section(rows))
    write_metrics(metrics, out / "metrics.json")
    write_report({k: v for k, v in metrics.items() if k != "delay_sensitivity"}, out / "report.md", sections)
    for name in runs:
        m = metrics[name]
        click.echo(f"{name:16s} success={m['success']} max|e|={_short(m['max_e'])} max|e'|={_short(m['max_edot'])} "
                   f"max|v|={_short(m['max_v'])}")
    click.echo(f"wrote {out}/report.md")
    if not all(metrics[name]["success"] for name in runs):
        sys.exit(1)


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("study"), show_default=True)
@click.option("--quick", is_flag=True, help="A small grid over 20 s (under 2 minutes).")
@click.option("--horizon", type=float, default=None, help="Seconds per run (default 120, 20 with --quick).")
@click.option("--workers", type=int, default=None, help="Parallel processes (default: the number of cores).")
@_bad_input
def study(out, quick, horizon, workers):
    """Scenario x direction x Nussbaum x robust option x dt over a long horizon: study.md, study.json,
    outcome-map.png. An interrupted study resumes from the runs already written in OUT/runs/."""
    from .plotting import outcome_map, save_figure
    from .report import study_markdown
    from .simulation.result import atomic_write
    from .study import run_study

    if workers is not None and workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {workers}")
    rows = run_study(out, quick=quick, horizon=horizon, workers=workers)
    horizon = rows[0]["horizon"] if rows else horizon
    atomic_write(out / "study.json", lambda tmp: Path(tmp).write_text(json.dumps(rows, indent=1) + "\n"))
    atomic_write(out / "study.md", lambda tmp: Path(tmp).write_text(study_markdown(rows, horizon) + "\n"))
    save_figure(outcome_map(rows), out / "outcome-map.png")
    bounded = sum(r["bounded"] for r in rows)
    click.echo(f"{bounded} of {len(rows)} runs bounded over {horizon:g} s; wrote {out}/study.md, study.json, outcome-map.png")


def _short(values):
    return "[" + ", ".join(f"{v:.3g}" for v in values) + "]"


def main(argv=None):
    """Entry point: click's usage errors become one line on stderr with exit code 2."""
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
