"""The workcell and the teaching demonstrations of sequential batch programming (thesis
7.2.5): peg-in-hole with an optional obstacle (Fig. 7.6), weight-based sorting of cartons
that look the same (Fig. 7.10), three alternatives at one pick location (Fig. 7.13)."""

from __future__ import annotations

import numpy as np
import pytest

from fof_framework.constants import HOLDING, MOVING, NO_OBJECT, SAMPLE_RATE
from fof_framework.demo.model import Demonstration
from fof_framework.demo.teaching.solutions import (
    CASES,
    DESIGNS,
    EMPTY_CARTON,
    FULL_CARTON,
    HOLE_PLACE,
    OBSTACLE,
    OBSTACLE_TRAY_PLACE,
    PEG,
    PEG_STAND_PLACE,
    PICK_PLACE,
    PROFILE,
    SUPPLY,
    PayloadSensingRobot,
    alternatives_demonstrations,
    apply_sbp_masses,
    arrange_sbp_world,
    carrying,
    carton_demonstrations,
    peg_insert_demonstrations,
    sbp_workcell,
)
from fof_framework.kb import KnowledgeBase
from fof_framework.sim.world import SimWorld

sim = pytest.mark.sim

G = 9.81
WEIGHT_DIFFERENCE = (0.85 - 0.15) * G  # 6.87 N
SEED = 0


def workcell() -> KnowledgeBase:
    kb = KnowledgeBase()
    kb.load(sbp_workcell())
    return kb


def carry_force(demo: Demonstration) -> float:
    """Median vertical wrist force while the object is held and lifted, N."""
    mask = carrying(demo)
    assert mask.sum() > 2 * SAMPLE_RATE, demo.name  # at least 2 s of transport
    return float(np.median(demo.force[mask, 2]))


def segment(demo: Demonstration, label: str, which: int = 0):
    return [s for s in demo.segments if s.label == label][which]


# ---------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="module")
def cartons() -> list[Demonstration]:
    return carton_demonstrations(("full", "empty", "full", "empty"), seed=SEED)


@pytest.fixture(scope="module")
def alternatives() -> list[Demonstration]:
    return alternatives_demonstrations(("empty_box", "full_box", "profile"), seed=SEED)


@pytest.fixture(scope="module")
def pegs() -> tuple[list[Demonstration], list[Demonstration]]:
    """Nominal and obstacle runs of the same two persons (same seeds: the same motion)."""
    return (
        peg_insert_demonstrations(2, seed=SEED),
        peg_insert_demonstrations(2, seed=SEED, obstacle=True),
    )


@pytest.fixture(scope="module")
def every_demo(cartons, alternatives, pegs) -> list[Demonstration]:
    return [*cartons, *alternatives, *pegs[0], *pegs[1]]


# ---------------------------------------------------------------------------- the workcell


def test_workcell_conforms_to_the_shapes():
    report = workcell().validate()
    assert report.conforms, report.lines()


def test_cartons_look_the_same_and_differ_in_mass():
    kb = workcell()
    full, empty = kb.design(DESIGNS[FULL_CARTON]), kb.design(DESIGNS[EMPTY_CARTON])
    assert full.geometry == empty.geometry and full.rgba == empty.rgba
    assert full.friction == empty.friction
    assert kb.grasp_set(DESIGNS[FULL_CARTON]) == kb.grasp_set(DESIGNS[EMPTY_CARTON])
    assert (full.mass, empty.mass) == (0.85, 0.15)
    profile = kb.design(DESIGNS[PROFILE])
    assert profile.mass == pytest.approx(0.70) and profile.geometry != full.geometry


def test_peg_fits_the_bore_with_1_mm_clearance():
    kb = workcell()
    peg = kb.design(DESIGNS[PEG]).geometry
    assert peg.kind == "cylinder" and peg.radius is not None
    bore_flat = 0.0165 * np.cos(np.pi / 64)  # the 64-gon bore of housing_with_bore.obj
    assert 0.0009 < bore_flat - peg.radius < 0.0011
    hole = kb.world_pose(HOLE_PLACE)
    inserted = hole @ kb.placement(DESIGNS[PEG], HOLE_PLACE)
    assert inserted.position[2] - hole.position[2] == pytest.approx(peg.height / 2)


@sim
def test_workcell_stands_still_in_the_simulation():
    kb = workcell()
    with SimWorld(kb) as world:
        robot = PayloadSensingRobot(world, dt=0.02)
        bodies = [a for a in world.bodies if a != world.robot_iri]
        before = {a: world.pose_of(a).position.copy() for a in bodies}
        robot.step(50)
        for a in bodies:
            assert kb.world_pose(a).position == pytest.approx(before[a], abs=1e-9)
            moved = np.linalg.norm(world.pose_of(a).position - before[a])
            assert moved < 2e-4, f"{kb.qname(a)} moved {moved * 1000:.2f} mm"


# ---------------------------------------------------------------------------- the world


@pytest.mark.parametrize(
    ("case", "obstacle"),
    [("peg", True), ("peg", False), ("full", False), ("empty", True), ("profile", False)],
)
def test_arrange_keeps_the_kb_valid(case, obstacle):
    kb = workcell()
    rng = np.random.default_rng(3)
    arrange_sbp_world(kb, "profile", rng, obstacle=not obstacle)  # from another arrangement
    arrangement = arrange_sbp_world(kb, case, rng, obstacle=obstacle)
    report = kb.validate()
    assert report.conforms, report.lines()
    on_pick = [kb.qname(a) for a in kb.artifacts_on(PICK_PLACE)]
    assert on_pick == ([] if case == "peg" else [arrangement.picked])
    assert [kb.qname(a) for a in kb.artifacts_on(HOLE_PLACE)] == ([OBSTACLE] if obstacle else [])
    if not obstacle:
        assert [kb.qname(a) for a in kb.artifacts_on(OBSTACLE_TRAY_PLACE)] == [OBSTACLE]
    assert [kb.qname(a) for a in kb.artifacts_on(PEG_STAND_PLACE)] == [PEG]
    for artifact, home in SUPPLY.items():
        expected = [] if artifact == arrangement.picked else [artifact]
        assert [kb.qname(a) for a in kb.artifacts_on(home)] == expected
    moved = PEG if arrangement.picked is None else arrangement.picked
    spread = 0.0005 if moved == PEG else 0.003
    assert max(abs(v) for v in arrangement.offset) <= spread
    nominal = kb.design(DESIGNS[moved]).mass
    assert arrangement.masses[moved] == pytest.approx(nominal, rel=0.1)
    assert arrangement.masses[moved] != nominal  # drawn


def test_arrange_without_rng_is_nominal_and_rejects_unknown_cases():
    kb = workcell()
    arrangement = arrange_sbp_world(kb, "empty_box")
    assert arrangement.picked == EMPTY_CARTON and arrangement.offset == (0.0, 0.0)
    placed = kb.world_pose(EMPTY_CARTON).position
    expected = (
        kb.world_pose(PICK_PLACE) @ kb.placement(DESIGNS[EMPTY_CARTON], PICK_PLACE)
    ).position
    assert placed == pytest.approx(expected)
    assert arrangement.masses[EMPTY_CARTON] == 0.15
    assert set(CASES) >= {"peg", "full", "empty", "profile"}
    with pytest.raises(ValueError, match="unknown case"):
        arrange_sbp_world(kb, "half_full")


@sim
def test_apply_masses_sets_the_drawn_masses_in_the_simulation():
    kb = workcell()
    arrangement = arrange_sbp_world(kb, "full", np.random.default_rng(1))
    with SimWorld(kb) as world:
        apply_sbp_masses(world, arrangement)
        for artifact, mass in arrangement.masses.items():
            assert world.mass_of(world.body_of(artifact)) == pytest.approx(mass)
        assert world.pose_of(FULL_CARTON).position == pytest.approx(
            kb.world_pose(FULL_CARTON).position
        )


# ---------------------------------------------------------------------------- demonstrations


@sim
def test_demonstrations_are_valid_50_hz_recordings(every_demo):
    for demo in every_demo:
        assert demo.sample_rate == SAMPLE_RATE
        assert demo.data.shape == (len(demo), 15) and len(demo) > 10 * SAMPLE_RATE
        assert np.isfinite(demo.data).all(), demo.name
        assert np.allclose(np.diff(demo.times), 1.0 / SAMPLE_RATE)
        assert np.allclose(np.linalg.norm(demo.quaternion, axis=1), 1.0, atol=1e-6)
        assert ((demo.gripper >= 0.0) & (demo.gripper <= 1.0)).all()
        assert set(np.unique(demo.grasp)) <= {NO_OBJECT, MOVING, HOLDING}
        assert demo.environment == "sbp_workstation" and demo.label == demo.attributes["kind"]
        assert demo.labels is not None and len(demo.labels) == len(demo)
        assert demo.grasp[0] == NO_OBJECT and demo.grasp[-1] == NO_OBJECT
    names = [d.name for d in every_demo]
    assert len(set(names)) == len(names)


@sim
def test_the_object_is_held_from_the_pick_until_the_release(every_demo):
    for demo in every_demo:
        pick, place = segment(demo, "pick"), segment(demo, "place")
        assert (demo.grasp[pick.end : place.start] == HOLDING).all(), demo.name
        assert (demo.grasp[place.end :] == NO_OBJECT).all(), demo.name
        assert carrying(demo).sum() > 2 * SAMPLE_RATE


@sim
def test_the_wrist_feels_the_weight_of_full_and_empty_cartons(cartons):
    force = {
        k: [carry_force(d) for d in cartons if d.label == k]
        for k in ("full_carton", "empty_carton")
    }
    assert len(force["full_carton"]) == len(force["empty_carton"]) == 2
    full, empty = np.mean(force["full_carton"]), np.mean(force["empty_carton"])
    # up to the sensor setup of each demonstration (bias, drift, payload identification)
    assert full == pytest.approx(0.85 * G, abs=1.0)
    assert empty == pytest.approx(0.15 * G, abs=1.0)
    assert full - empty == pytest.approx(WEIGHT_DIFFERENCE, abs=1.0)
    for kind, values in force.items():  # one kind, one weight: a fifth of the difference
        assert np.ptp(values) < 0.2 * WEIGHT_DIFFERENCE, (kind, values)


@sim
def test_one_kind_takes_one_path_and_the_kinds_share_the_pick(cartons):
    def grasp_point(d):  # TCP where the fingers closed on the carton
        return d.position[int(np.flatnonzero(d.grasp == HOLDING)[0])]

    def set_down(d):  # TCP where the gripper opens
        return d.position[segment(d, "place").start]

    full = [d for d in cartons if d.label == "full_carton"]
    empty = [d for d in cartons if d.label == "empty_carton"]
    grasps = np.array([grasp_point(d) for d in cartons])
    assert np.ptp(grasps, axis=0).max() < 0.006  # the same pick for both kinds
    for group in (full, empty):
        ends = np.array([set_down(d) for d in group])
        assert np.ptp(ends, axis=0).max() < 0.012  # the same target, up to the person
        assert 0 < np.ptp([len(d) for d in group]) < 0.5 * len(group[0])  # timing varies
    gap = np.linalg.norm(set_down(full[0])[:2] - set_down(empty[0])[:2])
    assert gap > 0.25  # the left and the right box
    # the person differs a little between demonstrations of one kind
    a, b = full
    assert 0.0003 < np.linalg.norm(grasp_point(a) - grasp_point(b)) < 0.006


@sim
def test_alternatives_differ_in_weight_and_grasp(alternatives):
    by_kind = {d.label: d for d in alternatives}
    assert set(by_kind) == {"empty_box", "full_box", "profile"}
    f = {k: carry_force(d) for k, d in by_kind.items()}
    assert f["empty_box"] < f["profile"] < f["full_box"]
    assert f["profile"] == pytest.approx(0.70 * G, abs=1.0)

    def held(d):
        return np.flatnonzero(d.grasp == HOLDING)[0]

    z = {k: d.position[held(d), 2] for k, d in by_kind.items()}
    width = {k: d.gripper[held(d) + 5] for k, d in by_kind.items()}
    # the profile lies flat: grasped 0.115 m lower and narrower than a box
    assert z["empty_box"] - z["profile"] == pytest.approx(0.115, abs=0.005)
    assert width["profile"] < width["empty_box"] - 0.2
    ends = {k: d.position[segment(d, "place").start, :2] for k, d in by_kind.items()}
    assert (
        min(np.linalg.norm(ends[a] - ends[b]) for a in ends for b in ends if a < b) > 0.25
    )  # three targets


@sim
def test_peg_goes_in_with_small_forces(pegs):
    nominal, _ = pegs
    for demo in nominal:
        assert demo.attributes["depth_reached"] > 0.028
        assert demo.attributes["depth_final"] > 0.028
        push = segment(demo, "peg_in_hole")
        pushing = demo.force[push.end - 30 : push.end - 15, 2]  # the hold at the bottom
        assert -6.0 < np.median(pushing) < -0.3
        assert np.abs(demo.force[push.start : push.end, :2]).max() < 5.0


@sim
def test_the_obstacle_blocks_the_peg(pegs):
    nominal, blocked = pegs
    for free, stuck in zip(nominal, blocked, strict=True):
        assert stuck.attributes["obstacle"] and not free.attributes["obstacle"]
        assert stuck.attributes["depth_reached"] == pytest.approx(0.01, abs=0.002)
        assert free.attributes["depth_final"] - stuck.attributes["depth_final"] > 0.017

        def hold_force(d):
            push = segment(d, "peg_in_hole")
            return float(np.median(d.force[push.end - 30 : push.end - 15, 2]))

        assert hold_force(stuck) < hold_force(free) - 7.0  # pressed onto the obstacle
        # the same person and motion up to the insertion
        first = segment(free, "peg_in_hole").start
        assert segment(stuck, "peg_in_hole").start == first
        assert np.abs(free.position[:first] - stuck.position[:first]).max() < 1e-3


def test_unknown_kinds_are_rejected_before_any_simulation():
    with pytest.raises(ValueError, match="unknown carton kind"):
        carton_demonstrations(("full", "half"))
    with pytest.raises(ValueError, match="unknown kind"):
        alternatives_demonstrations(("profile", "full"))
    with pytest.raises(ValueError, match="n must be"):
        peg_insert_demonstrations(0)


@pytest.mark.slow
@sim
def test_demonstrations_are_reproducible():
    a = carton_demonstrations(("empty",), seed=7, teacher="brisk")[0]
    b = carton_demonstrations(("empty",), seed=7, teacher="brisk")[0]
    assert np.array_equal(a.data, b.data)
