"""Kinematic model of the Franka Panda arm: forward kinematics, Jacobian, inverse kinematics.

The model is built with pinocchio from the *same* URDF pybullet uses
(``pybullet_data/franka_panda/panda.urdf``), so FK agrees with the simulation.

Conventions:
    * ``q`` is the vector of the 7 arm joint angles (rad), shape (7,);
    * the two finger joints are **locked** at ``finger_opening`` (m per finger, default
      0.04 = fully open, 0.08 m between the fingers) with ``pin.buildReducedModel``; the
      finger collision geometry therefore moves rigidly with the hand;
    * every pose returned is in the WORLD frame: ``base_pose ∘ T_base_frame(q)``;
    * the flange is the URDF link ``panda_hand``; the TCP lies ``tcp_offset`` m along the
      flange z axis (between the fingertips).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dposv as _dposv

from ..geometry import Pose

ARM_JOINTS = tuple(f"panda_joint{i}" for i in range(1, 8))
"""Names of the 7 actuated arm joints, in ``q`` order."""

FLANGE_FRAME = "panda_hand"
TCP_FRAME = "tcp"
_IDENTITY = Pose.identity()
Q_HOME = np.array([0.0, -0.6, 0.0, -2.4, 0.0, 1.8, 0.785])
"""Home configuration (rad): gripper pointing down above the table."""


class UnreachableError(ValueError):
    """IK found no joint configuration reaching the target within tolerance."""


def default_urdf() -> Path:
    """Path of ``franka_panda/panda.urdf`` in pybullet_data."""
    import pybullet_data

    return Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"


def se3_from_pose(pose: Pose) -> pin.SE3:
    """pinocchio SE3 from a :class:`Pose`."""
    return pin.SE3(pose.rotation_matrix, np.asarray(pose.position, dtype=float))


def pose_from_se3(m: pin.SE3) -> Pose:
    """:class:`Pose` from a pinocchio SE3."""
    return Pose.from_matrix(m.homogeneous)


class RobotModel:
    """Pinocchio model of the Panda arm (7 DoF, fingers locked) placed at ``base_pose``.

    Args:
        urdf: URDF file; ``None`` = pybullet_data's ``franka_panda/panda.urdf``. Mesh
            ``package://`` paths are resolved against the URDF's directory and its parent.
        base_pose: pose of the URDF base link (``panda_link0``) in the world.
        tcp_offset: TCP distance along the flange z axis, m.
        finger_opening: position of each (locked) finger joint, m (clamped to limits).

    Attributes:
        model, data: reduced pinocchio model (nq = 7) and its data.
        collision_model: pinocchio GeometryModel of the links (meshes as loaded).
        base: ``base_pose`` as pinocchio SE3.
    """

    def __init__(
        self,
        urdf: str | os.PathLike[str] | None = None,
        base_pose: Pose = _IDENTITY,
        tcp_offset: float = 0.1034,
        finger_opening: float = 0.04,
    ) -> None:
        path = Path(urdf) if urdf is not None else default_urdf()
        if not path.is_file():
            raise FileNotFoundError(f"URDF not found: {path}")
        self.urdf = path
        package_dirs = [str(path.parent), str(path.parent.parent)]
        full, collision, _visual = pin.buildModelsFromUrdf(str(path), package_dirs=package_dirs)
        missing = [j for j in ARM_JOINTS if not full.existJointName(j)]
        if missing:
            raise ValueError(f"{path}: URDF lacks arm joints {missing}")
        locked = [jid for jid in range(1, full.njoints) if full.names[jid] not in ARM_JOINTS]
        q_ref = pin.neutral(full)
        for jid in locked:
            idx = full.joints[jid].idx_q
            for k in range(full.joints[jid].nq):
                lo, hi = full.lowerPositionLimit[idx + k], full.upperPositionLimit[idx + k]
                q_ref[idx + k] = float(np.clip(finger_opening, lo, hi))
        self.finger_opening = float(finger_opening)
        self.locked_q = q_ref
        if locked:
            model, collision = pin.buildReducedModel(full, collision, locked, q_ref)
        else:
            model = full
        if model.nq != 7:
            raise ValueError(f"{path}: expected 7 arm DoF after locking, got nq = {model.nq}")
        if not model.existFrame(FLANGE_FRAME):
            raise ValueError(f"{path}: URDF lacks the flange link {FLANGE_FRAME!r}")
        flange = model.getFrameId(FLANGE_FRAME)
        fr = model.frames[flange]
        tcp_placement = fr.placement * pin.SE3(np.eye(3), np.array([0.0, 0.0, tcp_offset]))
        model.addFrame(
            pin.Frame(TCP_FRAME, fr.parentJoint, flange, tcp_placement, pin.FrameType.OP_FRAME)
        )
        self.model = model
        self.data = model.createData()
        self.collision_model = collision
        self.tcp_offset = float(tcp_offset)
        self.base_pose = base_pose
        self.base = se3_from_pose(base_pose)
        self._base_rot6 = np.zeros((6, 6))
        self._base_rot6[:3, :3] = self.base.rotation
        self._base_rot6[3:, 3:] = self.base.rotation
        self.flange_id = flange
        self.tcp_id = model.getFrameId(TCP_FRAME)
        self.lower = model.lowerPositionLimit.copy()
        self.upper = model.upperPositionLimit.copy()
        self.joint_names = ARM_JOINTS

    # ------------------------------------------------------------------ basics
    @property
    def nq(self) -> int:
        """Number of arm joints (7)."""
        return int(self.model.nq)

    def joint_limits(self) -> tuple[NDArray, NDArray]:
        """``(lower, upper)`` URDF position limits, rad, each of shape (7,)."""
        return self.lower.copy(), self.upper.copy()

    def check_q(self, q: ArrayLike) -> NDArray:
        """``q`` as a float array of shape (7,); raises ValueError otherwise."""
        arr = np.asarray(q, dtype=float)
        if arr.shape != (self.nq,):
            raise ValueError(f"q must have shape ({self.nq},), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"q has non-finite entries: {arr.tolist()}")
        return arr

    def within_limits(self, q: ArrayLike, tol: float = 0.0) -> bool:
        """True if ``q`` lies within the joint limits (± ``tol`` rad)."""
        arr = self.check_q(q)
        return bool(np.all(arr >= self.lower - tol) and np.all(arr <= self.upper + tol))

    def _frame_id(self, frame: str) -> int:
        if frame == "tcp":
            return self.tcp_id
        if frame in ("flange", FLANGE_FRAME):
            return self.flange_id
        if not self.model.existFrame(frame):
            raise ValueError(f"unknown frame {frame!r}; use 'tcp', 'flange' or a URDF link name")
        return self.model.getFrameId(frame)

    def _frame_se3(self, q: NDArray, fid: int) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.base * self.data.oMf[fid]

    # ------------------------------------------------------------------ kinematics
    def frame_pose(self, q: ArrayLike, frame: str) -> Pose:
        """World pose of a URDF link / frame (``'tcp'``, ``'flange'`` or a link name)."""
        return pose_from_se3(self._frame_se3(self.check_q(q), self._frame_id(frame)))

    def fk(self, q: ArrayLike) -> Pose:
        """World pose of the flange (URDF link ``panda_hand``) at ``q`` (7,) rad."""
        return self.frame_pose(q, FLANGE_FRAME)

    def tcp(self, q: ArrayLike) -> Pose:
        """World pose of the TCP (flange + ``tcp_offset`` along its z axis)."""
        return self.frame_pose(q, TCP_FRAME)

    def jacobian(self, q: ArrayLike, frame: str = "tcp") -> NDArray:
        """Geometric Jacobian (6, 7) of ``frame``: rows ``[v (m/s); ω (rad/s)]`` of the frame
        origin, expressed in WORLD axes (pinocchio LOCAL_WORLD_ALIGNED, rotated by the base)."""
        arr = self.check_q(q)
        j = pin.computeFrameJacobian(
            self.model, self.data, arr, self._frame_id(frame), pin.LOCAL_WORLD_ALIGNED
        )
        return self._base_rot6 @ j

    # ------------------------------------------------------------------ IK
    def random_q(self, rng: np.random.Generator) -> NDArray:
        """Uniformly random configuration within the joint limits, shape (7,)."""
        return rng.uniform(self.lower, self.upper)

    def ik(
        self,
        target: Pose,
        q0: ArrayLike | None = None,
        *,
        frame: str = "tcp",
        name: str = "target",
        restarts: int = 20,
        rng: np.random.Generator | int | None = None,
        tol: float = 1e-4,
        rot_tol: float = 1e-3,
        max_iter: int = 100,
        damping: float = 1e-3,
    ) -> NDArray:
        """Joint configuration (7,) whose ``frame`` reaches the world pose ``target``.

        Damped least squares on the local-frame pose error ``log6(T(q)^-1 T_target)``
        with steps clamped to the joint limits; first from ``q0`` (default: home), then
        from up to ``restarts`` random configurations drawn from ``rng`` (an int seeds a
        fresh generator; ``None`` = seed 0, so results are deterministic).

        Args:
            target: desired world pose of ``frame``.
            tol: position tolerance, m; rot_tol: orientation tolerance, rad.

        Raises:
            UnreachableError: no attempt converged; the message names ``name``, the target
                and the best residual.
        """
        fid = self._frame_id(frame)
        goal = self.base.actInv(se3_from_pose(target))  # target in the base frame
        if not isinstance(rng, np.random.Generator):
            rng = np.random.default_rng(0 if rng is None else rng)
        starts: list[NDArray] = [
            np.clip(self.check_q(q0) if q0 is not None else Q_HOME, self.lower, self.upper)
        ]
        best = (np.inf, np.inf)
        for attempt in range(restarts + 1):
            q = starts[0].copy() if attempt == 0 else self.random_q(rng)
            ok, q, pos_err, rot_err = self._dls(q, goal, fid, tol, rot_tol, max_iter, damping)
            if ok:
                return q
            if pos_err + rot_err < best[0] + best[1]:
                best = (pos_err, rot_err)
        p = np.round(np.asarray(target.position), 4).tolist()
        raise UnreachableError(
            f"IK failed for {name} (frame {frame!r}, position {p}, "
            f"quaternion {np.round(np.asarray(target.quaternion), 4).tolist()}): best residual "
            f"{best[0]:.4g} m / {best[1]:.4g} rad after {restarts + 1} attempts "
            f"(tolerance {tol:g} m / {rot_tol:g} rad)"
        )

    def _dls(
        self,
        q: NDArray,
        goal: pin.SE3,
        fid: int,
        tol: float,
        rot_tol: float,
        max_iter: int,
        damping: float,
    ) -> tuple[bool, NDArray, float, float]:
        # Python overhead dominates at 7 DoF: LAPACK Cholesky solve of the SPD system
        # (J Jᵀ + λI) x = e, and |R v| computed as |v| (rotations keep lengths).
        model, data = self.model, self.data
        lower, upper = self.lower, self.upper
        damp = damping * np.eye(6)
        goal_t = goal.translation
        pos_err = rot_err = np.inf
        for _ in range(max_iter):
            pin.framesForwardKinematics(model, data, q)
            cur = data.oMf[fid]
            err = pin.log6(cur.actInv(goal)).vector  # local frame, [v; ω]
            v, w = err[:3], err[3:]
            pos_err = math.sqrt(float(v @ v))
            rot_err = math.sqrt(float(w @ w))
            if pos_err < tol and rot_err < rot_tol:
                # recompute the true residual (log6 linear part is not the position error)
                d = cur.translation - goal_t
                pos_true = math.sqrt(float(d @ d))
                if pos_true < tol:
                    return True, q, pos_true, rot_err
            j = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL)
            _, x, info = _dposv(j @ j.T + damp, err)
            if info != 0:  # not positive definite (damping 0 at a singularity)
                x = np.linalg.solve(j @ j.T + damp, err)
            dq = j.T @ x
            norm = math.sqrt(float(dq @ dq))
            if norm > 0.5:
                dq *= 0.5 / norm
            q = np.minimum(np.maximum(q + dq, lower), upper)
        return False, q, pos_err, rot_err


def sample_reachable(model: RobotModel, rng: np.random.Generator, n: int) -> list[NDArray]:
    """``n`` random configurations within limits (helper for tests and benchmarks)."""
    return [model.random_q(rng) for _ in range(n)]


__all__: Sequence[str] = (
    "ARM_JOINTS",
    "Q_HOME",
    "RobotModel",
    "UnreachableError",
    "default_urdf",
    "pose_from_se3",
    "se3_from_pose",
)
