"""The ``grail`` command: a thin Hydra app around :func:`grail.pipeline.run`.

Before Hydra creates a run folder, the command composes the config from the same overrides and
checks it (types, bounds, group choices, key names), so a bad value stops with one line on
stderr, exit code 2, and nothing on disk or in MLflow. Each value of a sweep is checked too.
"""

from __future__ import annotations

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

from grail.config import CONF_DIR, build, register_configs, validate
from grail.errors import ConfigError, GrailError
from grail.infra.startup import start_up_over

log = logging.getLogger("grail")
EXIT_BAD_INPUT = 2
EXIT_LOST = 1  # a sweep job lost with its cluster node: not bad input, but no traceback either

register_configs()


def _group_options(group: str) -> list[str]:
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
                parent, _, leaf = key.rpartition(".")
                return f"{key}: unknown key{' in ' + parent if parent else ''} (is '{leaf}' misspelt?)"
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


def check_config(cfg: DictConfig, environment: bool = True) -> None:
    """Check a composed config (without its ``hydra`` node): values, the parts' constructors and,
    with ``environment``, what the machine must offer; raise ConfigError on the first problem."""
    validate(cfg)
    _check_parts(cfg)
    if environment:
        _check_environment(cfg)


def _check_environment(cfg: DictConfig) -> None:
    """What the machine must offer before a run starts: a writable outputs folder with room,
    a reachable run store, and the API key a real provider needs (its name, never its value)."""
    from pathlib import Path

    from grail.tracking.tracker import check_writable

    check_writable(Path(cfg.paths.outputs), "paths.outputs")
    build(cfg.tracking).check()
    from grail.llm.cache import check_store

    check_store(cfg.llm.get("store", "disk"), cfg.llm.get("redis_url"))  # a shared Redis store must answer now
    key_env = cfg.llm.get("api_key_env")
    if key_env and not os.environ.get(key_env) and not cfg.llm.get("api_key_optional"):
        raise ConfigError(f"llm.api_key_env: the environment variable {key_env} is not set; "
                          f"export it with the API key of {cfg.llm.model}")
    if cfg.llm.get("api_base") and cfg.llm.get("offline") is None:  # a server that is down: one line now
        from grail.llm.endpoint import check_reachable

        check_reachable(cfg.llm.api_base)


def _check_parts(cfg: DictConfig) -> None:
    """Build the parts whose constructors check relations between values, or their input files;
    check that every stage in ``stages`` exists and comes after the stages it needs."""
    from grail.pipeline import stage_classes

    stage_classes(cfg)
    for part in (cfg.actuation, cfg.simulator):  # a replay simulator reads and checks its log here
        build(part)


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
        print(f"grail: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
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
    gc.disable()  # start-up allocates what lives as long as the process (grail.infra.startup)
    try:
        _main()
    finally:
        start_up_over()


def _main() -> None:
    from hydra._internal.utils import get_args_parser

    args, _ = get_args_parser().parse_known_args()
    if args.help:  # ours: no config composition, the internal schema groups hidden
        from grail.commands.quick import help_text

        print(help_text())
        return
    if args.shell_completion and any(o.startswith("query=") for o in args.overrides):
        from grail.commands.quick import complete_from_environment

        print(complete_from_environment())
        return
    informational = args.help or args.hydra_help or args.cfg or args.info or args.shell_completion
    if not informational and not args.multirun and _one_composition_will_do(args):
        _run_once(args.overrides, args.config_name or "config")
        _exit_now()
    if not informational:
        try:
            precheck(args.overrides, args.config_name or "config")
        except GrailError as exc:
            print(f"grail: error: {exc}", file=sys.stderr)
            sys.exit(EXIT_BAD_INPUT)
    if not args.multirun:
        _hydra_main()
        return
    os.environ["HYDRA_FULL_ERROR"] = "1"  # let a sweep's own failure reach the lines below, not a traceback
    try:
        _hydra_main()
    except GrailError as exc:
        print(f"grail: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)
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
    Everything the run makes is written and closed before :func:`_run_once` returns."""
    import atexit

    atexit._run_exitfuncs()
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _one_composition_will_do(args: Any) -> bool:
    """A plain single run (no other config folder, no rerun, no mode set by hand), which
    :func:`_run_once` runs as Hydra's ``run`` would; anything else goes through Hydra's own main."""
    return (args.config_path is None and args.config_dir is None and args.experimental_rerun is None
            and not any(o.lstrip("+~").startswith("hydra.mode") for o in args.overrides))


def _run_once(overrides: Sequence[str], config_name: str) -> None:
    """One run, its config composed once and checked before anything is written.

    Hydra's own main composes the config twice for a run (to learn the mode, then to run), and a
    separate check would compose it a third time (~0.3 s each). The steps below are those of
    Hydra's ``Hydra.run``: the config is composed, the callbacks start (the run's folder is
    claimed), ``run_job`` makes the folder, writes ``.hydra/`` and calls the task.
    """
    from hydra._internal.callbacks import Callbacks
    from hydra._internal.hydra import Hydra
    from hydra._internal.utils import create_automatic_config_search_path, run_and_report
    from hydra.core.utils import run_job
    from hydra.types import HydraContext
    from omegaconf import open_dict, read_write

    from grail.tracking import tracker as tracking

    overrides = [*overrides, "hydra.mode=RUN"]  # what Hydra's main adds when the config sets no mode
    try:
        _check_overrides(overrides)
        app = Hydra.create_main_hydra2(task_name="grail",
                                       config_search_path=create_automatic_config_search_path(None, None,
                                                                                              str(CONF_DIR)))
        try:
            cfg = app.compose_config(config_name=config_name, overrides=overrides, with_log_configuration=True,
                                     run_mode=RunMode.RUN)
        except Exception as exc:
            raise _composition_error(exc, overrides) from None
        task_cfg = cfg.copy()
        with read_write(task_cfg), open_dict(task_cfg):
            del task_cfg["hydra"]
        if task_cfg.tracking.get("enabled") and str(task_cfg.tracking.get("_target_", "")).endswith(".MLflowTracker"):
            tracking.start_child_early()  # mlflow is imported beside the check's imports of the stages
        check_config(task_cfg)
    except GrailError as exc:
        tracking.drop_early_child()
        print(f"grail: error: {exc}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)

    def run() -> None:
        HydraConfig.instance().set_config(cfg)
        callbacks = Callbacks(cfg)
        callbacks.on_run_start(config=cfg, config_name=config_name)
        ret = run_job(hydra_context=HydraContext(config_loader=app.config_loader, callbacks=callbacks),
                      task_function=_task, config=cfg, job_dir_key="hydra.run.dir", job_subdir_key=None,
                      configure_logging=True)
        callbacks.on_run_end(config=cfg, config_name=config_name, job_return=ret)
        _ = ret.return_value  # raises the task's own exception, as Hydra's run does

    run_and_report(run)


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
