"""The schemas of the swappable parts: one dataclass per option of a config group, in Hydra's ConfigStore.

Each YAML file of these groups names its schema in its defaults (``/schema/<group>/<name>@_here_``),
so OmegaConf checks the types when the config is composed; the bounds declared on the fields
(:func:`grail.config.bounds.bounded`) are checked before any work starts. A schema gives types
and bounds; the values are in the YAML (a default here only where no option states one, and the
``${...}`` links to the top-level values). The stages and the task families declare their own
schemas, in their modules (``schemas`` of a stage, ``schema`` of a family), so adding one touches
nothing here.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Optional

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from grail.config.bounds import bounded
from grail.config.resolvers import register_resolvers
from grail.offline.mistakes import DOMAIN_MISTAKES, GENPLAN_MISTAKES
from grail.trajectory import MAPPABLE, UNIT_FACTORS
from grail.trajectory import VELOCITY_CHANNELS


# --- simulator / actuation -------------------------------------------------------------------

@dataclass
class PyBulletSimulatorConfig:
    _target_: str = "grail.sim.pybullet_sim.PyBulletSimulator"
    rate_hz: float = bounded(gt=0, le=1000)
    physics_hz: int = bounded(gt=0, le=10000)  # a whole multiple of rate_hz
    noise_std: float = bounded(ge=0, le=1.0)
    max_linear_accel: float = bounded(ge=0)  # m/s^2 of the base controller, 0 = no limit
    max_angular_accel: float = bounded(ge=0)  # rad/s^2, 0 = no limit
    seed: int = "${seed}"  # type: ignore[assignment]
    robot: str = bounded(choices=("diffdrive", "omni"))
    room_size_m: float = bounded(gt=2)
    progress: bool = "${progress}"  # type: ignore[assignment]


@dataclass
class DrakeSimulatorConfig(PyBulletSimulatorConfig):
    """The same settings as PyBullet's; Drake's MultibodyPlant does the physics (optional extra)."""

    _target_: str = "grail.sim.drake_sim.DrakeSimulator"


@dataclass
class ReplayUnitsConfig:
    time: str = bounded(choices=tuple(UNIT_FACTORS["time"]))
    length: str = bounded(choices=tuple(UNIT_FACTORS["length"]))
    angle: str = bounded(choices=tuple(UNIT_FACTORS["angle"]))
    linear_velocity: str = bounded(choices=tuple(UNIT_FACTORS["linear_velocity"]))
    angular_velocity: str = bounded(choices=tuple(UNIT_FACTORS["angular_velocity"]))


# GRAIL name -> column of a CSV/Parquet log; null = a column of that very name. A dataclass, so a
# misspelt name is an unknown key and `simulator.columns.t=stamp` overrides work.
ReplayColumnsConfig = dataclasses.make_dataclass(
    "ReplayColumnsConfig", [(name, Optional[str], field(default=None)) for name in MAPPABLE])


@dataclass
class ReplayConfig:
    """A recorded robot log instead of a simulation (grail/sim/replay.py)."""

    _target_: str = "grail.sim.replay.ReplaySimulator"
    path: str = MISSING
    format: str = bounded(choices=("auto", "csv", "parquet", "rosbag1", "rosbag2", "mcap"))
    rate_hz: Optional[float] = bounded(gt=0, le=1000)  # the table GRAIL analyses; null: the log's own rate
    drive_rate_hz: float = bounded(gt=0, le=1000)  # plans are driven in the simulated maze at this rate
    max_jitter: float = bounded(gt=0)  # the log's rate is measured; irregular intervals are refused
    max_gap_s: float = bounded(gt=0)
    columns: Any = field(default_factory=ReplayColumnsConfig)  # GRAIL name -> column (CSV/Parquet)
    units: ReplayUnitsConfig = field(default_factory=ReplayUnitsConfig)
    velocity_frame: str = bounded(choices=("body", "world"))
    label_column: Optional[str] = MISSING
    odometry_topic: str = MISSING
    imu_topic: Optional[str] = MISSING
    cmd_vel_topic: Optional[str] = MISSING  # geometry_msgs/Twist(Stamped): the commanded actions, for the ARI
    cmd_vel_timeout_s: Optional[float] = bounded(gt=0)  # an older command counts as none (still)
    stamps: str = bounded(choices=("header", "log"))
    robot: str = bounded(choices=("diffdrive",))  # for plan execution in a simulated maze
    max_table_mb: float = bounded(gt=0)  # a larger CSV/Parquet log is refused (it is read whole)
    progress: bool = "${progress}"  # type: ignore[assignment]


@dataclass
class SegmentConfig:
    action: str = MISSING
    duration_s: float = bounded(1.0, gt=0)
    scale: float = bounded(1.0, gt=0)  # multiplies the action's twist: varied speeds


@dataclass
class TwistConfig:
    u: float = 0.0
    v: float = 0.0
    wz: float = 0.0


@dataclass
class ActuationConfig:
    _target_: str = "grail.sim.actuation.ActuationSequence"
    segments: list[SegmentConfig] = bounded(non_empty=True)
    commands: dict[str, TwistConfig] = bounded(non_empty=True)


# --- transform / clustering ------------------------------------------------------------------

ALL_CHANNELS = tuple(VELOCITY_CHANNELS)


@dataclass
class ArctanTransformConfig:
    _target_: str = "grail.symbols.transform.ArctanTransform"
    k: float = bounded(gt=0, le=1e6)
    deadband: float = bounded(ge=0)
    channels: list[str] = bounded(subset_of=ALL_CHANNELS, non_empty=True)
    scale: str = bounded(choices=("percentile", "none"))  # percentile: x / a percentile of the data; none: SI values
    scale_percentile: float = bounded(gt=0, le=100)


@dataclass
class IdentityTransformConfig:
    _target_: str = "grail.symbols.transform.IdentityTransform"
    channels: list[str] = bounded(subset_of=ALL_CHANNELS, non_empty=True)


@dataclass
class StandardTransformConfig:
    _target_: str = "grail.symbols.transform.StandardTransform"
    channels: list[str] = bounded(subset_of=ALL_CHANNELS, non_empty=True)


@dataclass
class HDBSCANConfig:
    _target_: str = "grail.symbols.cluster.HDBSCANClusterer"
    min_cluster_size: Optional[int] = bounded(ge=2)  # null: min_cluster_fraction of the samples
    min_cluster_fraction: float = bounded(gt=0, lt=1)
    min_samples: Optional[int] = bounded(ge=1)
    cluster_selection_epsilon: float = bounded(ge=0)
    cluster_selection_method: str = bounded(choices=("eom", "leaf"))
    metric: str = bounded(choices=("euclidean", "manhattan", "chebyshev"))
    allow_single_cluster: bool = MISSING
    max_fit_rows: Optional[int] = bounded(ge=100)  # null: fit every row; else a sample of this many, the rest assigned
    seed: int = "${seed}"  # type: ignore[assignment]  # draws the sample
    progress: bool = "${progress}"  # type: ignore[assignment]


# --- LLM -------------------------------------------------------------------------------------

@dataclass
class OfflineResponderConfig:
    """The scripted responder's settings; built into the provider handle the LLM client is given."""

    _target_: str = "grail.offline.provider.OfflineProvider"
    wrong_rate: float = bounded(ge=0, le=1)
    seed: int = "${seed}"  # type: ignore[assignment]
    domain_mistake: str = bounded(choices=DOMAIN_MISTAKES)
    genplan_mistake: str = bounded(choices=GENPLAN_MISTAKES)  # first generalized-planner program's mistake


@dataclass
class LLMConfig:
    _target_: str = "grail.llm.client.LLMClient"
    model: str = MISSING
    api_base: Optional[str] = None
    api_key_env: Optional[str] = None
    api_key_optional: bool = False  # local servers (vLLM, llama.cpp, LM Studio, Ollama) need no key
    temperature: float = bounded(0.0, ge=0, le=2)
    max_tokens: int = bounded(2048, gt=0)  # an upper bound for long answers: a domain, a program (candidates: their own)
    timeout_s: float = bounded(60.0, gt=0)
    max_retries: int = bounded(4, ge=0, le=20)
    backoff_s: float = bounded(1.0, ge=0)
    concurrency: int = bounded(ge=1, le=256)
    cache_dir: str = "${paths.llm_cache}"
    cache: bool = True
    store: str = bounded("disk", choices=("disk", "redis"))  # the response store: a folder, or a shared Redis
    redis_url: str = "redis://127.0.0.1:6379/0"  # llm.store=redis: the server every node reaches
    offline: Optional[OfflineResponderConfig] = None
    embedding_model: Optional[str] = None
    progress: bool = "${progress}"  # type: ignore[assignment]


# --- symbols: VSMA ---------------------------------------------------------------------------

@dataclass
class VSMAConfig:
    """How VSMA vectorizes the candidate phrases (grail/symbols/vsma.py); one option per file in conf/symbols/vsma/."""

    _target_: str = MISSING


@dataclass
class TfidfVSMAConfig(VSMAConfig):
    _target_: str = "grail.symbols.vsma.TfidfVSMA"


@dataclass
class EmbeddingVSMAConfig(VSMAConfig):
    _target_: str = "grail.symbols.vsma.EmbeddingVSMA"


# --- validator, planner ---------------------------------------------------------------------

@dataclass
class FastDownwardConfig:
    _target_: str = "grail.pddl.fast_downward.FastDownward"
    search: str = MISSING  # optimal; hmax supports conditional effects (lmcut does not)
    time_limit_s: float = bounded(gt=0)
    memory_limit_mb: int = bounded(ge=64)
    workers: int = bounded(ge=0, le=256)  # 0 = one per core
    grounder: str = bounded(choices=("grail", "fast_downward"))  # GRAIL's STRIPS grounder, or the translator
    grounder_bound: int = bounded(ge=1)  # bindings GRAIL's grounder may test on a task; past it, the translator


@dataclass
class GeneralizedPlannerConfig:
    """An LLM-written Python planner, debugged on training problems, run sandboxed (grail/pddl/genplan.py)."""

    _target_: str = "grail.pddl.genplan.GeneralizedPlanner"
    max_debug: int = bounded(ge=0, le=20)  # feedback-and-correct rounds after the first program
    n_training: int = bounded(ge=1, le=20)  # training problems, drawn by the task family
    time_limit_s: float = bounded(gt=0, le=600)  # per problem, in the sandbox
    memory_limit_mb: int = bounded(ge=128, le=65536)  # address space of the sandbox process
    workers: int = bounded(ge=0, le=256)  # sandbox processes for the evaluation problems; 0 = one per core
    strategy_prompt: str = MISSING
    prompt: str = MISSING
    debug_prompt: str = MISSING


@dataclass
class GatesConfig:
    """Outcome gates: a run whose task failed one ends with exit code 3 (conf/gates/default.yaml)."""

    goals_reached: bool = MISSING  # execution: every driven maze ends at its goal
    min_solved: float = bounded(ge=0, le=1)  # plan: the fraction of evaluation tasks with a validated plan
    not_below_reference: bool = MISSING  # plan: no plan shorter than the fewest steps the robot's moves allow
    max_length_ratio: Optional[float] = bounded(ge=1)  # plan: total plan length / the reference's; null = off


# --- tracking --------------------------------------------------------------------------------

@dataclass
class MLflowConfig:
    _target_: str = "grail.tracking.tracker.MLflowTracker"
    enabled: bool = MISSING
    tracking_uri: str = MISSING
    experiment: str = MISSING
    run_name: Optional[str] = None  # null: named by the overrides that change what runs


# --- top level -------------------------------------------------------------------------------

@dataclass
class PathsConfig:
    root: str = MISSING
    outputs: str = MISSING
    llm_cache: str = MISSING
    mlflow_uri: str = MISSING
    prompts: str = MISSING  # the packaged templates (grail.prompts); a folder of your own to change them


@dataclass
class GrailConfig:
    """The top-level values of ``conf/config.yaml``. The config groups are not fields: each part's YAML
    names its schema above, a task family's class and a stage declare theirs (``schema``, ``schemas``),
    so a new one needs no line here."""

    paths: PathsConfig = field(default_factory=PathsConfig)
    stages: list[str] = bounded(non_empty=True)  # the pipeline, in order (grail/stages/)
    seed: int = bounded(ge=0)
    progress: bool = MISSING
    figures: bool = MISSING  # false: a run draws no figure
    sweep_metric: str = bounded(choices=("ari", "dbcv", "n_clusters"))  # what the app returns to a sweeper


SCHEMAS: dict[str, dict[str, type]] = {
    "simulator": {"pybullet": PyBulletSimulatorConfig, "drake": DrakeSimulatorConfig, "replay": ReplayConfig},
    "actuation": {"actuation": ActuationConfig},
    "transform": {"arctan": ArctanTransformConfig, "identity": IdentityTransformConfig,
                  "standard": StandardTransformConfig},
    "clustering": {"hdbscan": HDBSCANConfig},
    "llm": {"llm": LLMConfig},
    "symbols/vsma": {"tfidf": TfidfVSMAConfig, "embedding": EmbeddingVSMAConfig},
    "tracking": {"mlflow": MLflowConfig},
    "validator": {"fast_downward": FastDownwardConfig},
    "planner": {"fast_downward": FastDownwardConfig, "generalized": GeneralizedPlannerConfig},
    "gates": {"default": GatesConfig},
}


def register_configs() -> None:
    """Register the parts' schemas (``/schema/<group>/<name>`` in YAML defaults) and the ``grail`` resolver."""
    register_resolvers()
    cs = ConfigStore.instance()
    for group, schemas in SCHEMAS.items():
        for name, node in schemas.items():
            cs.store(group=f"schema/{group}", name=name, node=node)
