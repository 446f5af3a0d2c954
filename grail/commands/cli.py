"""The ``grail`` command: a thin Hydra app around :func:`grail.pipeline.run`.

Before Hydra creates a run folder, the config Hydra composed is checked (types, bounds, group
choices, key names), so a bad value stops with one line on stderr, exit code 2, and nothing on
disk or in MLflow. Each value of a sweep is composed and checked before the sweep starts.
Exit codes: 0 the task succeeded; 2 bad input (a value, a file, an LLM that never gave a usable
reply); 3 the run did its work and wrote it all, but its task failed an outcome gate (the one
line names it, the MLflow run is FAILED); 1 a sweep job lost with its cluster node, or a bug.
"""

from __future__ import annotations

import argparse
import gc
import logging
import math
import os
import re
import sys
from typing import Any, NoReturn, Sequence

import hydra
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.core.override_parser.types import ValueType
from hydra.types import RunMode
from omegaconf import DictConfig

from grail.commands.checks import check_config
from grail.config.validation import unknown_key
from grail.config import CONF_DIR, register_configs
from grail.errors import ConfigError, GrailError, TaskFailed
from grail.infra.startup import start_up_over

log = logging.getLogger("grail")
EXIT_BAD_INPUT = 2
EXIT_TASK_FAILED = 3  # the run did its work and wrote it all, but its task failed an outcome gate (grail/errors.py)
EXIT_LOST = 1  # a sweep job lost with its cluster node: not bad input, but no traceback either

register_configs()


def _group_options(group: str) -> list[str]:
    """A group's options as Hydra finds them (GRAIL's YAML files and those of Hydra's plugins)."""
    from hydra import initialize_config_dir

    if not GlobalHydra.instance().is_initialized():
        with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
            return _group_options(group)
    loader = GlobalHydra.instance().config_loader()
    return sorted(o for o in loader.get_group_options(group) if not o.startswith("schema"))


def _composition_error(exc: BaseException, overrides: Sequence[str]) -> BaseException:
    """What to raise for a composition that failed: a KeyboardInterrupt when a Ctrl-C lies behind
    ``exc`` (Hydra turns one that lands while it reads a config file into an error of its own), so
    the command ends as interrupted, not with a config error; else the one-line ConfigError."""
    cause: BaseException | None = exc
    for _ in range(20):  # (a chain, not a cycle: bounded all the same)
        if cause is None:
            break
        if isinstance(cause, KeyboardInterrupt):
            return KeyboardInterrupt()
        cause = cause.__cause__ or cause.__context__
    return ConfigError(_explain(exc, overrides))


def _explain(exc: BaseException, overrides: Sequence[str]) -> str:
    """Turn Hydra's multi-line composition errors into one line naming the override at fault."""
    from hydra.errors import MissingConfigException

    text = str(exc)
    if isinstance(exc, MissingConfigException) or "Could not find" in text:
        for override in overrides:
            key, _, value = override.lstrip("+~").partition("=")
            if "." not in key and f"'{key}/" in text:
                return f"{key}={value}: no such option; choose one of: {', '.join(_group_options(key))}"
    if "Could not override" in text or "not in struct" in text:
        for override in overrides:
            key = override.lstrip("+~").partition("=")[0]
            if f"'{key}'" in text:
                return unknown_key(key)
    from grail.config import one_line

    cause = exc.__cause__ or exc.__context__
    if cause is not None and "Error merging override" in text:
        override = text.rsplit("Error merging override", 1)[1].strip()
        return f"{override}: {str(cause).strip().splitlines()[0]}"
    return one_line(exc)


def _sweep_points(overrides: Sequence[str]) -> list[list[str]]:
    """Override lists to check: each value of every sweep once (others at their first value)."""
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    choices: list[list[str]] = []
    for override in parsed:
        if override.get_key_element().startswith("hydra"):
            choices.append([])
            continue
        if override.is_sweep_override():
            try:
                values = list(override.sweep_string_iterator())
            except Exception:  # interval() and other ranges a sweeper samples: checked per job
                choices.append([])
                continue
            key = override.get_key_element()
            choices.append([f"{key}={v}" for v in values])
        else:
            choices.append([override.input_line])
    firsts = [c[0] for c in choices if c]
    points = [firsts]
    for i, options in enumerate(choices):
        for option in options[1:]:
            point = [c[0] for j, c in enumerate(choices) if c and j != i] + [option]
            points.append(point)
    return points


_SECRET_KEY = re.compile(r"(api_?key|secret|token|password)$", re.IGNORECASE)


def _refuse_slips(overrides: Sequence[str]) -> None:
    """Overrides that compose but would fail later or leak: a secret (Hydra saves every override
    in the run's ``.hydra/overrides.yaml``), an interval that only a sampling sweeper can use."""
    parsed = OverridesParser.create().parse_overrides(list(overrides))
    sweeper = next((str(o.value()) for o in parsed if o.get_key_element() == "hydra/sweeper"), "basic")
    for override in parsed:
        key = override.get_key_element()
        if _SECRET_KEY.search(key.rsplit(".", 1)[-1]):
            raise ConfigError(f"{key}: an API key is never taken on the command line (Hydra would save it in the "
                              "run's .hydra/overrides.yaml); export it in the environment variable that "
                              "llm.api_key_env names (e.g. OPENAI_API_KEY) instead")
        if override.value_type == ValueType.INTERVAL_SWEEP and sweeper == "basic":
            raise ConfigError(f"{override.input_line}: an interval is sampled by a sweeper such as Optuna, but this "
                              f"sweep uses Hydra's basic sweeper; give a list or a range ({key}=1,2,5,10 or "
                              f"{key}=range(1,11)), or choose an Optuna sweeper (hydra/sweeper=symbols_dbcv)")


def precheck(overrides: Sequence[str], config_name: str = "config") -> None:
    """Compose and validate the config for these overrides; raise ConfigError on the first problem."""
    from hydra import compose, initialize_config_dir

    points = _check_overrides(overrides)
    GlobalHydra.instance().clear()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        for i, point in enumerate(points):
            try:
                cfg = compose(config_name=config_name, overrides=point)
            except Exception as exc:
                raise _composition_error(exc, point) from None
            check_config(cfg, environment=i == 0)
    GlobalHydra.instance().clear()


def _check_overrides(overrides: Sequence[str]) -> list[list[str]]:
    """What can be checked without composing: the override syntax, slips, the launcher's cluster.
    Returns the override lists to compose and check (see :func:`_sweep_points`)."""
    try:
        points = _sweep_points(overrides)
    except Exception as exc:  # the override syntax itself
        raise ConfigError(f"bad override: {str(exc).splitlines()[0]}") from None
    _refuse_slips(overrides)
    from grail.commands.launchers import check_launcher

    check_launcher(overrides)  # Slurm or a Ray head must be there before the sweep's folder is made
    return points


def _task(cfg: DictConfig) -> float:
    from grail import pipeline

    start_up_over()
    hydra_cfg = HydraConfig.get()
    try:
        result = pipeline.run(cfg, hydra_cfg.runtime.output_dir)
    except (GrailError, OSError) as exc:
        if isinstance(exc, OSError):  # a full disk or a folder made read-only during the run
            exc = GrailError(f"cannot write {exc.filename or 'a file'}: {exc.strerror or exc}")
        log.error("%s", exc)
        if hydra_cfg.mode == RunMode.MULTIRUN:  # one bad job must not take the sweep down
            print(f"grail: error: job {hydra_cfg.job.num}: {exc}", file=sys.stderr)
            return _failed_trial(hydra_cfg, str(exc))
        if isinstance(exc, TaskFailed):
            print(exc.summary)
        print(f"grail: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_TASK_FAILED if isinstance(exc, TaskFailed) else EXIT_BAD_INPUT)
    print(pipeline.summary(result))
    if hydra_cfg.mode == RunMode.MULTIRUN and not math.isfinite(result.objective):
        return _failed_trial(hydra_cfg, f"{cfg.sweep_metric} is undefined for this run")
    return result.objective


class FailedTrial(str):
    """What a failed job returns to an Optuna sweeper: not a number, so the sweeper records the
    trial as failed and goes on (a NaN makes Optuna's ``study.tell`` raise and end the sweep)."""


def _failed_trial(hydra_cfg: Any, reason: str) -> Any:
    """NaN for Hydra's basic sweeper (a row in the sweep's table), a FailedTrial for Optuna."""
    if "optuna" in str(hydra_cfg.sweeper.get("_target_", "")).lower():
        return FailedTrial(reason)
    return float("nan")


_hydra_main: Any = hydra.main(config_path=str(CONF_DIR), config_name="config", version_base="1.3")(_task)


def main() -> None:
    """Entry point of ``grail`` and ``python -m grail``."""
    from grail.commands.output import pipe_safe_stdout

    gc.disable()  # start-up allocates what lives as long as the process (grail.infra.startup)
    try:
        with pipe_safe_stdout():
            _main()
    finally:
        start_up_over()


def command_line(argv: Sequence[str]) -> argparse.Namespace:
    """Hydra's documented command-line flags (``--hydra-help`` lists them), read to choose a path
    before Hydra's own main reads them again; anything else is left to Hydra."""
    parser = argparse.ArgumentParser(prog="grail", add_help=False)
    parser.add_argument("overrides", nargs="*")
    for flags in (("--help", "-h"), ("--hydra-help",), ("--version",), ("--resolve",), ("--run", "-r"),
                  ("--multirun", "-m"), ("--shell-completion", "-sc")):
        parser.add_argument(*flags, action="store_true")
    for flags in (("--cfg", "-c"), ("--package", "-p"), ("--config-path", "-cp"), ("--config-name", "-cn"),
                  ("--config-dir", "-cd"), ("--experimental-rerun",)):
        parser.add_argument(*flags)
    parser.add_argument("--info", "-i", nargs="?", const="all")
    return parser.parse_known_args(list(argv))[0]


def _main() -> None:
    args = command_line(sys.argv[1:])
    if args.help:  # ours: no config composition, the internal schema groups hidden
        from grail.commands.quick import help_text

        print(help_text())
        return
    if args.shell_completion and any(o.startswith("query=") for o in args.overrides):
        from grail.commands.quick import complete_from_environment, hydra_completes

        if not hydra_completes():  # Hydra's own groups and keys: Hydra answers (it composes the config)
            print(complete_from_environment())
            return
    if args.hydra_help or args.version or args.cfg or args.info or args.shell_completion:
        _hydra_main()
        return
    multirun = args.multirun or any(o.replace(" ", "") == "hydra.mode=MULTIRUN" for o in args.overrides)
    if multirun or args.experimental_rerun is not None:
        _sweep(args)
    else:
        _run(args.overrides)
        _exit_now()


def _run(overrides: Sequence[str]) -> None:
    """A single run through Hydra's main. What needs no config is checked first; the composed config
    is checked by :class:`grail.commands.callbacks.ConfigCheckCallback` before the run folder is made,
    so Hydra composes it only for itself. A composition that fails ends in one line, not Hydra's."""
    try:
        _check_overrides(overrides)
    except GrailError as exc:
        _refuse(exc)
    from grail.commands import callbacks

    full_error = os.environ.get("HYDRA_FULL_ERROR")
    os.environ["HYDRA_FULL_ERROR"] = "1"  # Hydra's main raises a composition error instead of printing it
    callbacks.RUN_STARTED.clear()
    try:
        _hydra_main()
    except Exception as exc:
        if callbacks.RUN_STARTED:  # the run's own failure, not its config: a traceback, as Hydra's
            raise
        _refuse(_composition_error(exc, overrides))
    finally:
        if full_error is None:
            os.environ.pop("HYDRA_FULL_ERROR", None)
        else:
            os.environ["HYDRA_FULL_ERROR"] = full_error


def _refuse(exc: BaseException) -> NoReturn:
    if not isinstance(exc, GrailError):
        raise exc  # (a KeyboardInterrupt behind a composition error)
    print(f"grail: error: {exc}", file=sys.stderr)
    sys.exit(EXIT_BAD_INPUT)


def _sweep(args: argparse.Namespace) -> None:
    """A multirun (or a rerun): each value of the sweep checked first, then Hydra's main."""
    try:
        precheck(args.overrides, args.config_name or "config")
    except GrailError as exc:
        _refuse(exc)
    os.environ["HYDRA_FULL_ERROR"] = "1"  # let a sweep's own failure reach the lines below, not a traceback
    from grail.commands.callbacks import end_failed_sweeps

    try:
        try:
            _hydra_main()
        except Exception:
            end_failed_sweeps()  # its MLflow parent run FAILED, its folder released
            raise
    except GrailError as exc:
        _refuse(exc)
    except ValueError as exc:
        if "No trials are completed yet" not in str(exc):  # Optuna's study.best_trial
            raise
        print("grail: error: every trial of the sweep failed (each one's reason is above), so there is no best "
              "value", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
    except Exception as exc:
        if not lost_on_ray(exc):
            raise
        print(f"grail: error: {lost_on_ray(exc)}", file=sys.stderr)
        sys.exit(EXIT_LOST)


def _exit_now(code: int = 0) -> NoReturn:
    """End a finished run without the interpreter's teardown of every module (~0.5 s): the exit
    handlers run (the planner's workers are stopped), the logs and the streams are flushed.
    Everything the run makes is written and closed before Hydra's main returns. As the interpreter
    does, threads are shut down first: that tells executors (joblib's loky workers among them) to
    stop, so the exit handler that joins worker processes does not wait out their idle timeout."""
    import atexit
    import threading

    threading._shutdown()
    atexit._run_exitfuncs()
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


_RAY_LOSSES = ("NodeDiedError", "WorkerCrashedError", "ObjectLostError", "OwnerDiedError", "LocalRayletDiedError")


def lost_on_ray(exc: BaseException) -> str | None:
    """The one line for a sweep job that Ray gave up on (its node or worker died more often than
    ``max_retries``), or None for any other error (a job's own exception reaches Ray as RayTaskError)."""
    kind = type(exc)
    if kind.__module__ != "ray.exceptions" or kind.__name__ not in _RAY_LOSSES:
        return None
    first = (str(exc).strip().splitlines() or [""])[0][:200]
    return (f"a sweep job was lost on the Ray cluster after hydra.launcher.ray.remote.max_retries retries "
            f"({kind.__name__}: {first}); the finished jobs are recorded; rerun the same sweep: it asks only the "
            "prompts never answered")
