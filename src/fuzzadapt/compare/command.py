"""``fuzzadapt compare SPEC``: the command as a function (the CLI block in :mod:`fuzzadapt.cli` only
declares its options). Every option and the spec are checked before anything is written; the docs
file's regions too."""

from pathlib import Path

from ..errors import ConfigError

__all__ = ["compare_command", "check_docs"]


def check_docs(docs, regions, quick):
    """A ``--docs`` file must be a file holding every generated region of ``regions``; the
    documented tables are the full comparison's, so ``--quick`` cannot write them."""
    from ..outputs.regions import check_regions

    if docs is not None and quick:
        raise ConfigError("--docs: the documented tables come from the full comparison; drop --quick")
    check_regions(docs, regions)


def compare_command(spec, out, *, workers=None, batch=None, dask=None, quick=False, force=False, docs=None,
                    echo=print, engine="jax"):
    """Run (or resume) the comparison ``spec`` into the folder ``out``, write its outputs and
    manifest and, with ``docs``, rewrite that file's generated tables; ``echo`` says what was
    done. Returns the :class:`~fuzzadapt.compare.CompareResult`."""
    from ..campaign.engines import check_compute
    from ..campaign.spec_model import check_horizon_workers
    from ..outputs.provenance import now, write_folder_manifest
    from ..outputs.regions import fill_regions
    from . import load_compare_spec, run, write_outputs
    from .report import doc_regions, region_names

    check_horizon_workers(None, workers, "--{}")
    if batch is not None and batch < 1:
        raise ConfigError(f"--batch must be >= 1, got {batch}")
    if batch is not None and dask is not None:
        raise ConfigError("--batch and --dask are alternatives: give one")
    if Path(out).exists() and not Path(out).is_dir():
        raise ConfigError(f"--out: `{out}` is not a folder")
    check_compute(engine)  # a compiler for --engine c
    compare = load_compare_spec(spec)
    check_docs(docs, region_names(compare), quick)
    started = now()
    result = run(compare, out, workers=workers, batch=batch, dask=dask, force=force, quick=quick, compute=engine)
    files = write_outputs(result, out)
    db = Path(out) / "tune.db"
    seeds = {"random.seed": result.campaign.seed} if result.campaign.random else {}
    if compare.tune is not None:
        seeds["tune.seed"] = compare.tune.seed
    write_folder_manifest(out, [p for p in files + [db] if p.is_file()], started, seeds)
    f = result.facts
    bounded = int(result.frame["success"].sum())
    tuning = (f"{len(result.tunings)} tunings of {len(compare.tuned)} controllers" if compare.fronts and compare.tune
              else f"tuning {len(result.tunings)} controllers")
    figures = "compare.png, compare-fronts.png" if compare.fronts else "compare.png"
    echo(f"{bounded} of {f['runs']} held-out runs bounded ({f['computed']} computed, {f['engine']}, "
         f"{f['held_out_wall_s']:.1f} s; {tuning}, {f['tuning_computed']} trials "
         f"computed, {f['tuning_wall_s']:.1f} s); wrote {out}/compare.md, {figures}, sweep.parquet, manifest.json")
    if docs is not None:
        fill_regions(docs, doc_regions(compare, result.summary, result.paired, result.tunings, result.fronts,
                                       result.dominance))
        echo(f"rewrote the tables of {compare.name} in {docs}")
    return result
