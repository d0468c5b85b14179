"""Issue 11: insert and hand-over demonstrations in more than one way (families).

One seeded demonstration per new hole type, search kind and hand-over style, each on a
fresh scene (the result does not depend on which test ran before it on a worker).
"""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.demo.model import FORCE, GRASP
from fof_framework.demo.teaching import hand_over as hand_over_module
from fof_framework.demo.teaching import insert as insert_module
from fof_framework.demo.teaching.hand_over import hand_over
from fof_framework.demo.teaching.insert import FINGER_REACH, insert
from fof_framework.demo.teaching.scene import TOOLS, make_scene
from fof_framework.demo.teaching.synthesis import SCRIPTS
from fof_framework.recognition.pipeline import main_contact
from fof_framework.recognition.segmentation import ContactSegmenter

pytestmark = pytest.mark.sim

CONTACT = 5.0
"""Force of a contact the segmenter sees, N."""

# (family, environment, tool, seed, tilted hole)
INSERT_CASES = [
    ("search_sharp", "deep_block", "cylinder", 1, False),
    ("search_chamfered", "round_block", "cylinder", 2, False),
    ("direct", "round_block", "short_cylinder", 3, False),
    ("tilted", "shallow_block", "bar", 4, False),
    ("direct", "deep_block", "bar", 5, True),
]


def _labels(demo) -> np.ndarray:
    return np.array(demo.labels, dtype=object)


def _main_contact_labels(demo) -> np.ndarray:
    """Ground-truth labels of the contact segment ``fof evaluate`` would take."""
    segments = ContactSegmenter().segment(demo)
    assert segments, "no contact segment"
    return _labels(demo)[main_contact(demo, segments).slice]


@pytest.mark.parametrize(("family", "env", "tool", "seed", "tilted"), INSERT_CASES)
def test_insert_family_goes_in(family, env, tool, seed, tilted) -> None:
    with make_scene() as scene:
        demo = insert(
            scene,
            np.random.default_rng(seed),
            tool=tool,
            environment=env,
            family=family,
            tilted_hole=tilted,
        )
    a, x, lab = demo.attributes, demo.data, _labels(demo)
    assert (demo.label, demo.environment, demo.tool) == ("insert", env, tool)
    assert a["family"] == f"insert:{family}"
    assert a["hole"] == insert_module.BLOCKS[env].hole
    if family.startswith("search_"):
        assert a["chamfered"] == (family == "search_chamfered")
        assert a["search"] == "spiral"
    else:
        assert a["search"] == family
    assert (a["chamfer_width"] > 0.0) == a["chamfered"]
    assert 0.0003 <= a["clearance"] <= 0.002 and a["fit"] in ("tight", "loose")
    lo, hi = insert_module.BLOCKS[env].depth
    assert lo - 1e-9 <= a["hole_depth"] <= hi + 1e-9
    assert (a["hole_tilt"] > 0.0) == tilted
    if family == "tilted":
        assert np.radians(3.0) <= a["approach_tilt"] <= np.radians(8.0)
    else:
        assert a["approach_tilt"] == 0.0
    # the labelled insert phase has contact, and the segmenter's contact is the insert
    m = lab == "insert"
    assert (np.linalg.norm(x[m][:, FORCE], axis=1) > CONTACT).sum() >= 10
    assert (_main_contact_labels(demo) == "insert").mean() > 0.8
    # deep enough below the entry, and most of the way down the hole (or the fingers' reach)
    reachable = min(a["hole_depth"], a["reach"] - FINGER_REACH - 0.012)
    assert a["depth_reached"] >= max(0.005, 0.5 * reachable), a["depth_reached"]
    assert a["depth_final"] >= 0.005
    assert (x[:, GRASP] == 1).all()
    assert np.linalg.norm(x[:, FORCE], axis=1).max() < 60.0
    if family == "direct":  # no search: nothing touched before the peg is in the bore
        assert a["search_vias"] == 0 and a["search_strokes"] == 0
        first = np.flatnonzero(np.linalg.norm(x[:, FORCE], axis=1) > CONTACT)[0]
        assert lab[first] == "insert"


def test_insert_rejects_what_does_not_fit() -> None:
    with make_scene() as scene:
        with pytest.raises(ValueError, match="round hole"):
            insert(scene, np.random.default_rng(0), tool="bar", environment="round_block")
        with pytest.raises(ValueError, match="family"):
            insert(scene, np.random.default_rng(0), family="hammered")


def test_families_are_declared_and_drawn_evenly() -> None:
    assert SCRIPTS["insert"].environments == insert_module.ENVIRONMENTS
    assert SCRIPTS["hand_over"].environments == hand_over_module.ENVIRONMENTS
    assert set(hand_over_module.FAMILIES) == {
        "hand_over:touch",
        "hand_over:pull",
        "hand_over:push",
        "hand_over:lift",
    }
    assert 3 <= len(insert_module.FAMILIES) <= 6
    rng = np.random.default_rng(0)
    drawn = [insert_module._choose_variant(rng, None) for _ in range(400)]
    counts = {v: drawn.count(v) for v in insert_module.VARIANTS}
    assert min(counts.values()) >= 400 / len(counts) * 0.75, counts


@pytest.mark.parametrize(("env", "seed"), [("touch", 0), ("pull", 1), ("push", 1), ("lift", 1)])
def test_hand_over_style_force_direction(env, seed) -> None:
    with make_scene() as scene:
        demo = hand_over(scene, np.random.default_rng(seed), environment=f"hand_{env}")
    a, x, lab = demo.attributes, demo.data, _labels(demo)
    assert a["family"] == f"hand_over:{env}"
    assert demo.tool in TOOLS and demo.environment == f"hand_{env}"
    m = np.flatnonzero(lab == "hand_over")
    f = x[m][:, FORCE]
    norm = np.linalg.norm(f, axis=1)
    assert norm.max() > CONTACT and np.linalg.norm(x[:, FORCE], axis=1).max() < 100.0
    assert (_main_contact_labels(demo) == "hand_over").mean() > 0.8
    strong = f[norm > CONTACT]
    horizontal = np.linalg.norm(strong[:, :2], axis=1)
    # the wrench is what the tool exerts on the hand: against the hand's own push
    hand = np.asarray(a["direction"])
    if env == "touch":
        assert 5.0 <= a["force"] <= 12.0 and a["style"] in ("brief", "firm")
    if env == "push":
        assert 8.0 <= a["force"] <= 20.0
        assert np.median(horizontal / np.linalg.norm(strong, axis=1)) > 0.8  # mostly sideways
        assert np.median(strong[:, :2] @ hand[:2]) < 0.0  # the hand pushes, the tool resists
    if env == "lift":
        assert a["side"] == "below" and 0.01 <= a["lift"] <= 0.03
        assert np.median(strong[:, 2]) < -CONTACT  # the tool presses down on the lifting hand
        assert np.median(horizontal) < 0.3 * np.median(-strong[:, 2])
        rise = x[m, 2] - x[m[0], 2]
        assert rise.max() > 0.005  # the object goes up with the hand
    disp = np.linalg.norm(x[m, :3] - x[m[0], :3], axis=1).max()
    assert 0.001 < disp < 0.05
    assert (x[m, GRASP] == 1).all()
