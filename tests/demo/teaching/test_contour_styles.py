"""Contour along a straight edge (issue 11): a sideways force that does not turn, and a
motion across it — neither a slide (force into the surface) nor a push (motion along the
force)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, POSITION
from fof_framework.demo.teaching import make_scene
from fof_framework.demo.teaching.quality import label_span, longest_run
from fof_framework.demo.teaching.synthesis import demonstration

pytestmark = pytest.mark.sim

RATE = 50.0


@pytest.fixture(scope="module")
def edges():
    with make_scene() as scene:
        return [
            demonstration(scene, "contour", 21, i, environment="straight_edge", tool=tool)
            for i, tool in enumerate(("cylinder", "short_cylinder"))
        ]


def test_a_straight_edge_is_followed_with_a_steady_sideways_force(edges):
    for demo in edges:
        assert demo.attributes["family"] == "contour:straight_edge"
        assert demo.attributes["turn"] == 0.0
        span = label_span(demo, "contour")
        assert span is not None
        f = demo.data[span, FORCE]
        norm = np.linalg.norm(f, axis=1)
        steady = norm > 0.5 * demo.attributes["force"]
        assert steady.sum() > RATE  # a second and more of following
        assert longest_run(norm < 1.0) / RATE <= 0.15
        horizontal = np.linalg.norm(f[steady, :2], axis=1)
        assert np.median(horizontal / norm[steady]) > 0.8  # against the wall, not the table
        direction = np.degrees(np.arctan2(f[steady, 1], f[steady, 0]))
        assert np.ptp(np.unwrap(np.radians(direction))) < np.radians(35.0)  # does not turn
        # the tool moves along the wall: across the force, not with it
        p = demo.data[span, POSITION][steady]
        motion = p[-1, :2] - p[0, :2]
        assert np.linalg.norm(motion) > 0.02
        mean_force = f[steady, :2].mean(axis=0)
        cosine = abs(motion @ mean_force) / (np.linalg.norm(motion) * np.linalg.norm(mean_force))
        assert cosine < 0.4
