"""The simulator stage: run an actuation sequence on a robot and log the 13-value odometry table.

Any simulator (PyBullet here, Drake in the paper) is a class with a ``run`` method of the
:class:`Simulator` shape, chosen from ``conf/simulator/`` with ``_target_``. The PyBullet
implementation lives in :mod:`grail.sim.pybullet_sim`; it is not imported here so that loading
the package does not load the physics engine.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:  # the command line imports this package's constants: keep pandas out of its start-up
    import pandas as pd

    from grail.sim.actuation import ActuationSequence

__all__ = ["Simulator"]


@runtime_checkable
class Simulator(Protocol):
    """Anything that turns an actuation sequence into a trajectory table.

    The table has the columns :data:`grail.trajectory.COLUMNS` plus
    :data:`grail.trajectory.EVAL_COLUMN`, one row per sample.
    """

    def run(self, actuation: "ActuationSequence") -> "pd.DataFrame":
        """Execute ``actuation`` and return the logged table."""
        ...
