"""The work of ``fuzzadapt design``: options checked first, the design, then the outputs written
atomically (``designed.toml``, ``design.md``, the ``--docs`` region), nothing on bad input or a
plant that fails the check; when no candidate passes validation, ``design.md`` and the region say
why and there is no ``designed.toml``."""

from pathlib import Path

from ..errors import ConfigError

__all__ = ["design_command", "QUICK"]

#: ``--quick``: a few short runs, for a first look and the tests (the targets need the full sizes)
QUICK = dict(train_runs=2, train_horizon=3.0, validate_runs=2, validate_horizon=3.0, late=2.0,
             range_seconds=2.0, max_generations=1)


def design_command(plant, *, dt, budget, out, docs=None, workers=2, batch=None, compare=(), directions=(),
                   force=False, quick=False, seed=0, echo=print, engine="jax", progress=None, held_out=None,
                   search=True):
    """Run the design and write its outputs; returns the exit code (0, or 1 when the plant fails the
    check or no candidate passes validation; bad input raises :class:`ConfigError`). ``progress``:
    what the design says of each phase and the time left (the CLI writes it to stderr); ``held_out``:
    the validation's draws (``--held-out``, default :class:`~.core.Settings`' 64, split over the
    sign patterns); ``search`` False (``--no-search``): the preset validated as it is."""
    import dataclasses

    from ..io import write_text
    from ..outputs.provenance import now, refuse_overwrite, write_folder_manifest
    from ..outputs.regions import check_regions, fill_regions
    from .core import DesignRejected, NoCandidatePasses, Settings, design
    from .outputs import design_markdown, docs_region, write_design

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out: `{out}` is not a folder")
    refuse_overwrite([out / "designed.toml", out / "design.md"], force)
    if docs is not None:  # the region is checked before anything runs
        from ..config import scenario_data

        check_regions(docs, [f"design-{scenario_data(str(plant))[0].get('name', 'plant')}"])
    _whole("--seed", seed, 0)
    settings = dataclasses.replace(Settings(**(QUICK if quick else {})), seed=seed, search=bool(search))
    if held_out is not None:
        settings = dataclasses.replace(settings, validate_runs=_whole("--held-out", held_out, 1, " of draws"))
    started = now()
    try:
        result = design(plant, dt=dt, budget=budget, settings=settings, workers=workers, batch=batch, compare=compare,
                        directions=directions, compute=engine, progress=progress)
    except DesignRejected as exc:
        echo(str(exc))
        return 1
    except NoCandidatePasses as exc:  # design.md (and the region) say why; there is no designed.toml
        out.mkdir(parents=True, exist_ok=True)
        write_text(out / "design.md", design_markdown(exc.design))
        write_folder_manifest(out, [out / "design.md"], started, {"seed": seed})
        if docs is not None:
            fill_regions(docs, docs_region(exc.design))
        echo(f"fuzzadapt design: {exc} (see {out}/design.md; no designed.toml written)")
        return 1
    write_folder_manifest(out, write_design(out, result), started, {"seed": seed})
    if docs is not None:
        fill_regions(docs, docs_region(result))
    v = result.validation[result.chosen]
    echo(f"{result.chosen}: {v['bounded']} of {v['runs']} held-out runs bounded over "
         f"{result.settings.validate_horizon:g} s, late max |e| median {v['median_max_e']:.3g}; "
         f"{result.facts['wall_s']:.0f} s; wrote {out}/designed.toml, design.md" + (f", {docs}" if docs else ""))
    return 0


def _whole(option, value, minimum, what=""):
    """``value`` if it is a whole number >= ``minimum``, else a ConfigError naming ``option``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ConfigError(f"{option}: must be a whole number{what} >= {minimum}, got {value!r}")
    return value
