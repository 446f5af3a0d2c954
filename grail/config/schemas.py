"""The schemas of the swappable parts: one dataclass per option of a config group, in Hydra's ConfigStore.

Each YAML file under ``conf/<group>/`` names its schema in its defaults
(``/schema/<group>/<name>@_here_``), so OmegaConf checks the types when the config is composed;
the bounds declared on the fields (:func:`grail.config.bounds.bounded`) are checked before any
work starts. Read top to bottom in the order of ``conf/config.yaml``.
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
from grail.sim.units import MAPPABLE, UNIT_FACTORS
from grail.trajectory import VELOCITY_CHANNELS


# --- simulator / actuation -------------------------------------------------------------------

@dataclass
class PyBulletSimulatorConfig:
    _target_: str = "grail.sim.pybullet_sim.PyBulletSimulator"
    rate_hz: float = bounded(20.0, gt=0, le=1000)
    physics_hz: int = bounded(60, gt=0, le=10000)  # a whole multiple of rate_hz
    noise_std: float = bounded(0.02, ge=0, le=1.0)
    max_linear_accel: float = bounded(0.0, ge=0)  # m/s^2 of the base controller, 0 = no limit
    max_angular_accel: float = bounded(0.0, ge=0)  # rad/s^2, 0 = no limit
    seed: int = "${seed}"  # type: ignore[assignment]
    robot: str = bounded("diffdrive", choices=("diffdrive", "omni"))
    room_size_m: float = bounded(30.0, gt=2)
    progress: bool = "${progress}"  # type: ignore[assignment]


@dataclass
class DrakeSimulatorConfig(PyBulletSimulatorConfig):
    """The same settings as PyBullet's; Drake's MultibodyPlant does the physics (optional extra)."""

    _target_: str = "grail.sim.drake_sim.DrakeSimulator"


@dataclass
class ReplayUnitsConfig:
    time: str = bounded("s", choices=tuple(UNIT_FACTORS["time"]))
    length: str = bounded("m", choices=tuple(UNIT_FACTORS["length"]))
    angle: str = bounded("rad", choices=tuple(UNIT_FACTORS["angle"]))
    linear_velocity: str = bounded("m/s", choices=tuple(UNIT_FACTORS["linear_velocity"]))
    angular_velocity: str = bounded("rad/s", choices=tuple(UNIT_FACTORS["angular_velocity"]))


# GRAIL name -> column of a CSV/Parquet log; null = a column of that very name. A dataclass, so a
# misspelt name is an unknown key and `simulator.columns.t=stamp` overrides work.
ReplayColumnsConfig = dataclasses.make_dataclass(
    "ReplayColumnsConfig", [(name, Optional[str], field(default=None)) for name in MAPPABLE])


@dataclass
class ReplayConfig:
    """A recorded robot log instead of a simulation (grail/sim/replay.py)."""

    _target_: str = "grail.sim.replay.ReplaySimulator"
    path: str = MISSING
    format: str = bounded("auto", choices=("auto", "csv", "parquet", "rosbag1", "rosbag2", "mcap"))
    rate_hz: float = bounded(20.0, gt=0, le=1000)  # the table GRAIL analyses
    max_jitter: float = bounded(0.25, gt=0)  # the log's rate is measured; irregular intervals are refused
    max_gap_s: float = bounded(0.5, gt=0)
    columns: Any = field(default_factory=ReplayColumnsConfig)  # GRAIL name -> column (CSV/Parquet)
    units: ReplayUnitsConfig = field(default_factory=ReplayUnitsConfig)
    velocity_frame: str = bounded("body", choices=("body", "world"))
    label_column: Optional[str] = None
    odometry_topic: str = "/odom"
    imu_topic: Optional[str] = None
    cmd_vel_topic: Optional[str] = None  # geometry_msgs/Twist(Stamped): the commanded actions, for the ARI
    cmd_vel_timeout_s: Optional[float] = bounded(0.5, gt=0)  # an older command counts as none (still)
    stamps: str = bounded("header", choices=("header", "log"))
    robot: str = bounded("diffdrive", choices=("diffdrive",))  # for plan execution in a simulated maze
    physics_hz: int = bounded(240, gt=0, le=10000)
    max_table_mb: float = bounded(512.0, gt=0)  # a larger CSV/Parquet log is refused (it is read whole)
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
    segments: list[SegmentConfig] = bounded([], non_empty=True)
    commands: dict[str, TwistConfig] = bounded({}, non_empty=True)


# --- transform / clustering ------------------------------------------------------------------

ALL_CHANNELS = tuple(VELOCITY_CHANNELS)


@dataclass
class ArctanTransformConfig:
    _target_: str = "grail.symbols.transform.ArctanTransform"
    k: float = bounded(10.0, gt=0, le=1e6)
    deadband: float = bounded(0.05, ge=0)
    channels: list[str] = bounded(list(ALL_CHANNELS), subset_of=ALL_CHANNELS, non_empty=True)


@dataclass
class IdentityTransformConfig:
    _target_: str = "grail.symbols.transform.IdentityTransform"
    channels: list[str] = bounded(list(ALL_CHANNELS), subset_of=ALL_CHANNELS, non_empty=True)


@dataclass
class StandardTransformConfig:
    _target_: str = "grail.symbols.transform.StandardTransform"
    channels: list[str] = bounded(list(ALL_CHANNELS), subset_of=ALL_CHANNELS, non_empty=True)


@dataclass
class HDBSCANConfig:
    _target_: str = "grail.symbols.cluster.HDBSCANClusterer"
    min_cluster_size: int = bounded(30, ge=2)
    min_samples: Optional[int] = bounded(None, ge=1)
    cluster_selection_epsilon: float = bounded(0.0, ge=0)
    cluster_selection_method: str = bounded("eom", choices=("eom", "leaf"))
    metric: str = bounded("euclidean", choices=("euclidean", "manhattan", "chebyshev"))
    allow_single_cluster: bool = False


# --- LLM -------------------------------------------------------------------------------------

@dataclass
class OfflineResponderConfig:
    """The scripted responder's settings; built into the provider handle the LLM client is given."""

    _target_: str = "grail.offline.provider.OfflineProvider"
    wrong_rate: float = bounded(0.1, ge=0, le=1)
    seed: int = "${seed}"  # type: ignore[assignment]
    domain_mistake: str = bounded("none", choices=DOMAIN_MISTAKES)
    genplan_mistake: str = bounded("none", choices=GENPLAN_MISTAKES)  # first generalized-planner program's mistake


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
    concurrency: int = bounded(8, ge=1, le=256)
    cache_dir: str = "${paths.llm_cache}"
    cache: bool = True
    store: str = bounded("disk", choices=("disk", "redis"))  # the response store: a folder, or a shared Redis
    redis_url: str = "redis://127.0.0.1:6379/0"  # llm.store=redis: the server every node reaches
    offline: Optional[OfflineResponderConfig] = None
    embedding_model: Optional[str] = None
    progress: bool = "${progress}"  # type: ignore[assignment]


# --- symbols: candidates, VSMA, grounding ----------------------------------------------------

@dataclass
class CandidatesConfig:
    policy: str = bounded("all", choices=("all", "sample"))
    sample_per_cluster: int = bounded(25, ge=1)
    prompt: str = "candidate.txt"
    max_tokens: int = bounded(32, gt=0)  # a 1-3 word phrase: the answer budget of one observation's answer
    rows_per_request: int = bounded(25, ge=1, le=500)  # observations one request labels (1: a prompt each)
    rows_prompt: str = "candidate_rows.txt"  # the template of a request that labels several observations
    min_magnitude: float = bounded(0.05, ge=0)  # a velocity below this is "not moving" (prompt, meaning)
    active_fraction: float = bounded(0.05, gt=0, le=1)  # a channel moving this often appears in prompts


@dataclass
class GroundingConfig:
    cell_size_m: float = bounded(1.0, gt=0)
    turn_angle_deg: float = bounded(90.0, gt=0, le=360)
    still_duration_s: float = bounded(1.0, gt=0)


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


@dataclass
class SymbolsConfig:
    vsma: VSMAConfig = MISSING  # chosen by the group symbols/vsma (tfidf | embedding)
    candidates: CandidatesConfig = field(default_factory=CandidatesConfig)
    grounding: GroundingConfig = field(default_factory=GroundingConfig)


# --- domain, planner, execution ------------------------------------------------------------

@dataclass
class MazeTaskConfig:
    """Random open/blocked mazes (grail/tasks/maze.py); ``goal_facing`` asks for a heading at the goal."""

    _target_: str = "grail.tasks.maze.MazeTask"
    n: int = bounded(25, ge=1, le=10000)
    rows: int = bounded(10, ge=2, le=99)
    cols: int = bounded(10, ge=2, le=99)
    blocked_fraction: float = bounded(0.3, ge=0, lt=0.9)
    min_distance: Optional[int] = bounded(None, ge=1)  # start-goal Manhattan distance; null = half the span
    goal_facing: bool = False  # the goal must also be reached facing a given way
    seed: int = "${seed}"  # type: ignore[assignment]
    human_info: str = "maze_info.txt"  # the human-provided part of the domain prompt (Fig. 5D, blue)
    domain_name: str = "grail_maze"
    training_size: int = bounded(6, ge=3, le=20)  # the generalized planner's training mazes are n x n
    training_blocked_fraction: float = bounded(0.3, ge=0, lt=0.9)


@dataclass
class ColorMazeTaskConfig:
    """Random colour mazes (grail/tasks/color_maze.py): keep to white cells."""

    _target_: str = "grail.tasks.color_maze.ColorMazeTask"
    n: int = bounded(5, ge=1, le=1000)  # mazes (and Q-learning runs): seed i draws maze i and agent i
    rows: int = bounded(10, ge=4, le=99)  # including the red edge
    cols: int = bounded(10, ge=4, le=99)
    white_fraction: float = bounded(0.5, gt=0, lt=1)  # share of the free cells off the two guaranteed paths
    min_distance: Optional[int] = bounded(None, ge=1)  # start-goal Manhattan distance; null = half the inner span
    seed: int = "${seed}"  # type: ignore[assignment]
    human_info: str = "color_maze_info.txt"  # the only part of the domain prompt that differs from the maze
    domain_name: str = "grail_color_maze"


@dataclass
class DomainConfig:
    """The LLM writes the domain; the validator checks it on the task's problems (grail/stages/domain.py)."""

    prompt: str = "domain.txt"
    repair_prompt: str = "domain_repair.txt"
    max_repairs: int = bounded(3, ge=0, le=20)


@dataclass
class FastDownwardConfig:
    _target_: str = "grail.pddl.fast_downward.FastDownward"
    search: str = "astar(hmax())"  # optimal; hmax supports conditional effects (lmcut does not)
    time_limit_s: float = bounded(20.0, gt=0)
    memory_limit_mb: int = bounded(2048, ge=64)
    workers: int = bounded(0, ge=0, le=256)  # 0 = one per core
    grounder: str = bounded("grail", choices=("grail", "fast_downward"))  # GRAIL's STRIPS grounder where it applies


@dataclass
class GeneralizedPlannerConfig:
    """An LLM-written Python planner, debugged on training problems, run sandboxed (grail/pddl/genplan.py)."""

    _target_: str = "grail.pddl.genplan.GeneralizedPlanner"
    max_debug: int = bounded(4, ge=0, le=20)  # feedback-and-correct rounds after the first program
    n_training: int = bounded(3, ge=1, le=20)  # training problems, drawn by the task family
    time_limit_s: float = bounded(5.0, gt=0, le=600)  # per problem, in the sandbox
    memory_limit_mb: int = bounded(1024, ge=128, le=65536)  # address space of the sandbox process
    workers: int = bounded(0, ge=0, le=256)  # sandbox processes for the evaluation problems; 0 = one per core
    strategy_prompt: str = "genplan_strategy.txt"
    prompt: str = "genplan.txt"
    debug_prompt: str = "genplan_debug.txt"


@dataclass
class ExecutionConfig:
    enabled: bool = True
    mazes: int = bounded(2, ge=0)  # how many of the mazes the robot drives (in parallel); all 25 with 25
    physics_hz: int = bounded(60, gt=0, le=10000)  # physics steps per second while driving (a multiple of rate_hz)
    correction: bool = True  # closed-loop heading/centre correction between steps
    semantic_check: bool = True
    workers: int = bounded(0, ge=0, le=256)  # 0 = one per core


# --- PDDL model optimization (issue 5) ------------------------------------------------------

@dataclass
class AnalysisConfig:
    enabled: bool = True
    often_share: Optional[float] = bounded(None, gt=0, le=1)  # "often used" from this share of all steps; null = 1/(rules)
    never_share: float = bounded(0.0, ge=0, lt=1)  # a rule at or below this share of steps is "never used"
    ablate: str = bounded("rarely", choices=("rarely", "all"))  # which rules the sensitivity analysis removes
    penalty: float = bounded(500.0, gt=0)  # cost of a task that becomes unsolvable or times out
    frequency_weight: float = bounded(1.0, ge=0)
    sensitivity_weight: float = bounded(1.0, ge=0)
    sensitivity_scale: str = bounded("percent", choices=("percent", "delta"))


@dataclass
class ObjectiveConfig:
    name: str = bounded("planning_efficiency", choices=("planning_efficiency", "compute_cost"))
    max_cost_increase_pct: Optional[float] = bounded(0.0, ge=0)  # null = any increase; every task stays solvable


# --- colour-maze experiment (issue 6) -------------------------------------------------------

@dataclass
class QLearningConfig:
    alpha: float = bounded(0.1, gt=0, le=1)  # learning rate (the paper: 0.1)
    gamma: float = bounded(0.9, ge=0, lt=1)  # discount factor (the paper: 0.9)
    epsilon_start: float = bounded(1.0, ge=0, le=1)  # epsilon-greedy: exploration share of the first episode
    epsilon_min: float = bounded(0.05, ge=0, le=1)
    epsilon_decay: float = bounded(0.99, gt=0, le=1)  # epsilon is multiplied by this after every episode
    retrain_epsilon: str = bounded("restart", choices=("restart", "continue"))  # the retraining's schedule
    reward_step: float = bounded(-1.0, le=0)  # every step that lands on an allowed cell
    reward_goal: float = bounded(100.0, gt=0)  # reaching the blue cell (ends the episode)
    reward_forbidden: float = bounded(-100.0, le=0)  # entering a cell of the wrong colour (ends the episode)
    reward_wall: float = bounded(-10.0, le=0)  # a move into a red edge cell: the robot stays where it is
    max_episodes: int = bounded(3000, ge=1)  # per training; a training that never succeeds stops here
    max_steps: int = bounded(200, ge=1)  # per episode and per greedy check


@dataclass
class ColorMazeConfig:
    """The Fig. 11 experiment (grail/experiments/color_maze.py); its mazes are ``task=color_maze``."""

    invert_prompt: str = "invert.txt"
    qlearning: QLearningConfig = field(default_factory=QLearningConfig)


# --- tracking --------------------------------------------------------------------------------

@dataclass
class MLflowConfig:
    _target_: str = "grail.tracking.tracker.MLflowTracker"
    enabled: bool = True
    tracking_uri: str = "${paths.mlflow_uri}"
    experiment: str = "grail"
    run_name: Optional[str] = None


# --- top level -------------------------------------------------------------------------------

@dataclass
class PathsConfig:
    root: str = "${grail:cwd}"
    outputs: str = "${paths.root}/outputs"
    llm_cache: str = "${paths.outputs}/llm_cache"
    mlflow_uri: str = "sqlite:///${paths.outputs}/mlflow.db"
    prompts: str = "${grail:prompts}"  # the packaged templates (grail.prompts); a folder of your own to change them


@dataclass
class GrailConfig:
    simulator: Any = MISSING
    actuation: Any = MISSING
    transform: Any = MISSING
    clustering: Any = MISSING
    llm: Any = MISSING
    symbols: Any = MISSING
    tracking: Any = MISSING
    task: Any = None
    domain: Any = None
    validator: Any = None
    planner: Any = None
    execution: Any = None
    color_maze: Any = None
    analysis: Any = None
    objective: Any = None
    paths: PathsConfig = field(default_factory=PathsConfig)
    stages: list[str] = bounded(["simulate", "symbols"], non_empty=True)  # the pipeline, in order (grail/stages/)
    seed: int = bounded(0, ge=0)
    progress: bool = True
    figures: bool = True  # false: a run draws no figure (a sweep of many runs: ~1-2 s of CPU less each)
    sweep_metric: str = bounded("ari", choices=("ari", "dbcv", "n_clusters"))  # what the app returns to a sweeper


SCHEMAS: dict[str, dict[str, type]] = {
    "simulator": {"pybullet": PyBulletSimulatorConfig, "drake": DrakeSimulatorConfig, "replay": ReplayConfig},
    "actuation": {"actuation": ActuationConfig},
    "transform": {"arctan": ArctanTransformConfig, "identity": IdentityTransformConfig,
                  "standard": StandardTransformConfig},
    "clustering": {"hdbscan": HDBSCANConfig},
    "llm": {"llm": LLMConfig},
    "symbols": {"symbols": SymbolsConfig},
    "symbols/vsma": {"tfidf": TfidfVSMAConfig, "embedding": EmbeddingVSMAConfig},
    "tracking": {"mlflow": MLflowConfig},
    "task": {"maze": MazeTaskConfig, "color_maze": ColorMazeTaskConfig},
    "domain": {"default": DomainConfig},
    "validator": {"fast_downward": FastDownwardConfig},
    "planner": {"fast_downward": FastDownwardConfig, "generalized": GeneralizedPlannerConfig},
    "execution": {"execution": ExecutionConfig},
    "color_maze": {"default": ColorMazeConfig},
    "analysis": {"default": AnalysisConfig},
    "objective": {"planning_efficiency": ObjectiveConfig, "compute_cost": ObjectiveConfig},
}


def register_configs() -> None:
    """Register the schemas (``/schema/<group>/<name>`` in YAML defaults) and the ``grail`` resolver."""
    register_resolvers()
    cs = ConfigStore.instance()
    cs.store(name="grail_schema", node=GrailConfig)
    for group, schemas in SCHEMAS.items():
        for name, node in schemas.items():
            cs.store(group=f"schema/{group}", name=name, node=node)
