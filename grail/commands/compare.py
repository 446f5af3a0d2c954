"""``grail-compare``: the runs of an experiment or of one sweep side by side, read from MLflow.

Rows are runs; columns are the parameters that differ between them, then the chosen metrics.
It reads MLflow through its client API only, so it works the same on the SQLite store under
``outputs/`` and on a tracking server. The store and experiment default to those the ``grail``
app would use with the same overrides (``grail-compare paths.outputs=/tmp/x``).

    grail-compare                         # every run of the experiment
    grail-compare --sweep latest          # the jobs of the most recent sweep
    grail-compare --sweep latest --metrics dbcv,ari --sort dbcv --csv sweep.csv
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Sequence

from grail.errors import ConfigError, GrailError, InputError
from grail.tracking.comparison import DEFAULT_METRICS, compare, render

EXIT_BAD_INPUT = 2


def store_settings(overrides: Sequence[str]) -> tuple[str, str]:
    """(tracking URI, experiment) of the ``grail`` app's config composed with these overrides."""
    from hydra import compose, initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra

    from grail.config import CONF_DIR, one_line, register_configs

    register_configs()
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            cfg = compose(config_name="config", overrides=list(overrides))
            return str(cfg.tracking.tracking_uri), str(cfg.tracking.experiment)
    except GrailError:
        raise
    except Exception as exc:  # a bad override: Hydra's error, as one line
        raise ConfigError(one_line(exc)) from None
    finally:
        GlobalHydra.instance().clear()


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="grail-compare", description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("overrides", nargs="*",
                        help="grail config overrides that locate the store (e.g. paths.outputs=...)")
    parser.add_argument("--tracking-uri", help="MLflow tracking URI (default: the app's tracking.tracking_uri)")
    parser.add_argument("--experiment", help="MLflow experiment (default: the app's tracking.experiment)")
    parser.add_argument("--sweep", help="only the jobs of one sweep: latest, the parent run id, or the sweep folder")
    parser.add_argument("--metrics",
                        help=f"comma-separated metrics (default: those of {', '.join(DEFAULT_METRICS)} present)")
    parser.add_argument("--params", help="comma-separated parameters to show (default: those that differ)")
    parser.add_argument("--all-params", action="store_true", help="show every parameter")
    parser.add_argument("--sort", help="sort by this column, highest first")
    parser.add_argument("--csv", type=Path, help="also write the table (full run ids, full precision) to this CSV file")
    return parser


def _split(text: str | None) -> list[str] | None:
    return [t.strip() for t in text.split(",") if t.strip()] if text else None


def main(argv: Sequence[str] | None = None) -> None:
    """Entry point of ``grail-compare``."""
    args = _parser().parse_args(argv)
    try:
        uri, experiment = store_settings(args.overrides) if not (args.tracking_uri and args.experiment) else ("", "")
        table = compare(args.tracking_uri or uri, args.experiment or experiment, args.sweep,
                        _split(args.metrics), _split(args.params), args.all_params, args.sort)
        if args.csv is not None:
            try:
                args.csv.parent.mkdir(parents=True, exist_ok=True)
                table.to_csv(args.csv, index=False)
            except OSError as exc:
                raise InputError(f"--csv={args.csv}: cannot write it ({exc.strerror or exc})") from None
    except GrailError as exc:
        print(f"grail-compare: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    print(render(table))
    if args.csv is not None:
        print(f"\nwritten: {args.csv}")


if __name__ == "__main__":
    main()
