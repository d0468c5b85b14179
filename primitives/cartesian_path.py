"""<cartesian_path>: straight TCP segments through poses, e.g. approach and departure paths."""

from __future__ import annotations

from collections.abc import Sequence

from fof_framework.geometry import Pose
from fof_framework.primitive import Target
from fof_framework.primitive_support import PoseFollower


class CartesianPath(PoseFollower):
    """Move the TCP along straight lines through ``poses`` (world frame).

    Joint targets come from IK seeded along the path, so the motion stays continuous; it
    is not collision-checked (approach and departure paths lead into contact by design).

    Args:
        poses: TCP poses, in the world or relative to KB frames (resolved at the start).
        target_name: named in errors.
        step: Cartesian interpolation step in metres.
        velocity_scale: fraction of the joint velocity limits.
    """

    name = "cartesian_path"
    reads = ("robot joint state",)
    writes = ("robot joint positions",)

    def __init__(
        self,
        poses: Sequence[Target],
        target_name: str = "path",
        step: float = 0.005,
        velocity_scale: float = 0.2,
    ) -> None:
        super().__init__(
            poses=tuple(poses), target_name=target_name, step=step, velocity_scale=velocity_scale
        )

    def poses(self) -> list[Pose]:
        return self.resolve_all(self.params["poses"])


__all__ = ["CartesianPath"]
