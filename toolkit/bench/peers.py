r"""The toolkit's velocity-level step beside pink's and Robotics Toolbox's, same arm, same job.

The arm is ``arm7`` (its generated URDF, written to a temporary file for the peers that read
files). The job: the tip reaches a point 1 cm away along e1 (first), the joints stay near
their reference posture (second). Each library does one step of it from the same states:

- **toolkit**: ``TaskPriorityController.evaluate`` at velocity level, the tip task (CLIK)
  and :class:`~toolkit.potentials.PosturePotential` in the null space (4.18), exact solver;
- **pink**: ``Configuration.update(q)`` then ``solve_ik`` with a ``FrameTask`` on the tip
  (position cost 1, orientation cost 0) and a ``PostureTask`` (cost 1e-3), one row per QP
  solver qpsolvers has installed (pink's problem is a weighted QP, with the configuration
  and velocity limits of the URDF);
- **rtb**: Robotics Toolbox's C++ ``ETS.ik_NR`` limited to one iteration and one search,
  position rows only, pseudoinverse (it has no posture term).

Peers are optional (``pip install .[peers]``): a library that is not installed gives no row.
All are timed interleaved in one process, medians reported with the ratio peer / toolkit.
"""

from __future__ import annotations

import importlib.util
import logging
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from toolkit.bench.timing import Call, interleaved, median_us
from toolkit.description.presets import preset
from toolkit.description.urdf_writer import arm_urdf_string
from toolkit.kinematics.configuration import Configuration
from toolkit.model.loader import load
from toolkit.model.planar_model import PlanarModel
from toolkit.potentials import PosturePotential
from toolkit.simulation.controller import TaskPriorityController
from toolkit.simulation.threads import single_threaded_blas
from toolkit.tasks import PotentialTask, Task, TipPositionTask
from toolkit.trajectories.straight_line import straight_line

logger = logging.getLogger(__name__)

ARM = "arm7"
#: How far the tip target is from the tip at the state [m].
OFFSET = 0.01
#: pink's integration step (its task errors are divided by it) [s].
PINK_DT = 0.01
#: QP solvers tried for pink, when qpsolvers has them.
PINK_SOLVERS = ("daqp", "quadprog", "proxqp")


@dataclass(frozen=True)
class PeerRecord:
    """One peer's step against ours (times in microseconds)."""

    peer: str
    variant: str
    peer_us: float
    ours_us: float

    @property
    def ratio(self) -> float:
        """Peer / toolkit: how many times faster our step is."""
        return self.peer_us / self.ours_us

    def as_dict(self) -> dict[str, object]:
        """JSON record: ``peer``, ``variant``, ``peer_us``, ``ours_us``, ``ratio``."""
        return {
            "peer": self.peer,
            "variant": self.variant,
            "peer_us": round(self.peer_us, 2),
            "ours_us": round(self.ours_us, 2),
            "ratio": round(self.ratio, 2),
        }


def installed(module: str) -> bool:
    """Whether ``module`` can be imported."""
    return importlib.util.find_spec(module) is not None


def _ours(model: PlanarModel, q_ref: np.ndarray, states: list[tuple[np.ndarray, np.ndarray]]):
    controllers = []
    for _, target in states:
        tasks: list[Task] = [
            TipPositionTask(straight_line(target, target, 1.0), gain=1.0 / PINK_DT),
            PotentialTask([PosturePotential(q_ref, 1e-3)], gain=1.0),
        ]
        controllers.append(TaskPriorityController(model, tasks, "velocity"))

    def run(k: int) -> object:
        i = k % len(states)
        return controllers[i].evaluate(0.0, states[i][0])

    return run


def _pink(
    model: PlanarModel, q_ref: np.ndarray, states: list[tuple[np.ndarray, np.ndarray]], solver: str
):
    import pink
    import pinocchio as pin
    from pink.tasks import FrameTask, PostureTask

    configuration = pink.Configuration(model.model, model.model.createData(), q_ref)
    tip = FrameTask(
        model.model.frames[model.tip_frame_id].name, position_cost=1.0, orientation_cost=0.0
    )
    posture = PostureTask(cost=1e-3)
    posture.set_target(q_ref)
    targets = [pin.SE3(np.eye(3), model.plane.to_world(target)) for _, target in states]

    def run(k: int) -> object:
        i = k % len(states)
        configuration.update(states[i][0])
        tip.set_target(targets[i])
        return pink.solve_ik(configuration, [tip, posture], PINK_DT, solver=solver)

    return run


def _rtb(path: Path, model: PlanarModel, states: list[tuple[np.ndarray, np.ndarray]]):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        import roboticstoolbox as rtb

        robot = rtb.Robot.URDF(str(path))
    ets = robot.ets()
    mask = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    poses = []
    for _, target in states:
        pose = np.eye(4)
        pose[:3, 3] = model.plane.to_world(target)
        poses.append(pose)

    def run(k: int) -> object:
        i = k % len(states)
        return ets.ik_NR(
            poses[i], q0=states[i][0], ilimit=1, slimit=1, mask=mask, joint_limits=False, pinv=True
        )

    return run


def bench_peers(repeat: int = 300, seed: int = 0) -> list[PeerRecord]:
    """Time every installed peer beside our step; one record per peer variant."""
    spec = preset(ARM)
    model = load(arm_urdf_string(spec))
    q_ref = spec.q0_array
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(32):
        q = np.clip(
            q_ref + rng.uniform(-0.3, 0.3, model.dof), 0.95 * model.lower, 0.95 * model.upper
        )
        tip = Configuration(model, q).tip_position
        states.append((q, tip + np.array([OFFSET, 0.0])))
    peers: dict[tuple[str, str], Call] = {}
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{ARM}.urdf"
        path.write_text(arm_urdf_string(spec))
        if installed("pink") and installed("qpsolvers"):
            import qpsolvers

            for solver in PINK_SOLVERS:
                if solver in qpsolvers.available_solvers:
                    peers[("pink", f"solve_ik/{solver}")] = _pink(model, q_ref, states, solver)
        else:
            logger.info("pink is not installed: no pink rows")
        if installed("roboticstoolbox"):
            peers[("rtb", "ik_NR, 1 iteration")] = _rtb(path, model, states)
        else:
            logger.info("roboticstoolbox is not installed: no rtb rows")
        ours = _ours(model, q_ref, states)
        with single_threaded_blas():  # for every library alike, as in a simulation
            times = interleaved({("toolkit", "ours"): ours, **peers}, repeat)
    ours_us = median_us(times.pop(("toolkit", "ours")))
    return [
        PeerRecord(peer, variant, median_us(peer_times), ours_us)
        for (peer, variant), peer_times in times.items()
    ]
