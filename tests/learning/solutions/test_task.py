"""The learned solution pool as a file, a task step, RDF in the KB and ``fof learn
solutions`` (thesis 7.2), on the synthetic carton batch of ``test_clustering``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from fof_framework.demo.io import write_sequence
from fof_framework.demo.model import Demonstration
from fof_framework.kb import KnowledgeBase, SkillError
from fof_framework.kb.solutions import read_solution_pool
from fof_framework.kb.taskfiles import load_task
from fof_framework.learning.model_files import ModelFileError
from fof_framework.learning.solutions.model import learn_solutions, load_solutions
from fof_framework.learning.solutions.steps import scheduler_for, solutions_of

from ...conftest import run_fof
from .test_clustering import carton_batch

KINDS = ("full", "empty", "full", "empty", "full", "empty")


@pytest.fixture(scope="module")
def batch() -> list[np.ndarray]:
    return carton_batch(KINDS, seed=1)


@pytest.fixture(scope="module")
def demo_file(batch: list[np.ndarray], tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cartons") / "cartons.h5"
    demos = [
        Demonstration(b, name=f"carton{i}", labels=np.array(["move"] * len(b)))
        for i, b in enumerate(batch)
    ]
    write_sequence(path, demos)
    return path


def test_the_pool_file_round_trips_and_is_checked_by_hash(
    batch: list[np.ndarray], tmp_path: Path
) -> None:
    learned = learn_solutions(batch, 2, names=["full", "empty"], threshold=5.0, consecutive=20)
    assert learned.labels == (0, 1, 0, 1, 0, 1)
    assert learned.names == ("full", "empty")
    path = tmp_path / "pool.npz"
    sha = learned.save(path)
    again = load_solutions(path, sha)
    assert again.names == learned.names and again.labels == learned.labels
    assert (again.threshold, again.consecutive, again.strategy) == (5.0, 20, "shortest")
    for a, b in zip(learned.pool, again.pool, strict=True):
        np.testing.assert_array_equal(a.mean, b.mean)
        np.testing.assert_array_equal(a.action.covariance_, b.action.covariance_)
        assert a.demonstrations == b.demonstrations
        state = a.mean[len(a.mean) // 2] + 0.01
        np.testing.assert_allclose(
            a.factors.distances(state[None], np.array([len(a.mean) // 2])).total,
            b.factors.distances(state[None], np.array([len(b.mean) // 2])).total,
        )
    with pytest.raises(ModelFileError, match="SHA-256"):
        load_solutions(path, "0" * 64)
    path.write_bytes(b"not a model")
    with pytest.raises(ModelFileError, match="not a solution-pool model"):
        load_solutions(path)


def test_a_step_configures_algorithm_7(batch: list[np.ndarray], tmp_path: Path) -> None:
    learned = learn_solutions(batch, 2, names=["full", "empty"])
    path = tmp_path / "pool.npz"
    params = {"model": str(path), "model_sha256": learned.save(path)}
    nominal = scheduler_for(params)
    assert nominal.solution == learned.nominal_solution  # strategy iii: the shortest
    chosen = scheduler_for({**params, "nominal": "full", "threshold": 9.0, "consecutive": 5})
    assert chosen.solution == "full" and chosen.threshold == 9.0 and chosen.consecutive == 5
    blind = scheduler_for({**params, "monitoring": False})
    assert blind.threshold == float("inf")
    with pytest.raises(SkillError, match="nominal solution 'half' is not in the pool"):
        solutions_of({**params, "nominal": "half"})
    with pytest.raises(SkillError, match="SHA-256"):
        solutions_of({**params, "model_sha256": "f" * 64})


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda b: b[:1], "cannot make 2 solutions"),
        (lambda b: [b[0], np.tile(b[1], (12, 1))], "differ in length by more than 4×"),
        (lambda b: [b[0], np.where(np.arange(15) == 7, np.nan, b[1])], "NaN"),
    ],
)
def test_bad_batches_are_refused(batch: list[np.ndarray], make, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        learn_solutions(make(batch), 2)


def test_fof_learn_solutions_writes_the_task_the_pool_and_plots(
    demo_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "sort.ttl"
    plots = tmp_path / "plots"
    plots.mkdir()
    result = run_fof(
        "learn", "solutions", "--demos", str(demo_file), "--k", "2",
        "--names", "full,empty", "--out", str(out), "--plots", str(plots),
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "full" in result.stdout and "0, 2, 4" in result.stdout
    assert {p.name for p in plots.iterdir()} == {"solution_full.png", "solution_empty.png"}
    check = run_fof("validate", str(out))
    assert check.returncode == 0, check.stdout + check.stderr
    spec = load_task(out)
    assert [s.skill for s in spec.steps] == ["learned_solutions"]
    kb = KnowledgeBase()
    kb.load(out)
    step = kb.task_steps(kb.tasks()[0])[0].iri
    pool = read_solution_pool(kb, step)
    assert pool is not None
    assert [s.name for s in pool.solutions] == ["full", "empty"]
    assert [s.demonstrations for s in pool.solutions] == [(0, 2, 4), (1, 3, 5)]
    assert pool.sha256 == spec.steps[0].params["model_sha256"]
    assert (pool.threshold, pool.consecutive, pool.strategy) == (6.0, 30, "shortest")


def test_fof_learn_solutions_refuses_bad_input_and_writes_nothing(
    demo_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "t.ttl"
    many = run_fof("learn", "solutions", "--demos", str(demo_file), "--k", "7", "--out", str(out))
    assert many.returncode == 1 and "cannot make 7 solutions" in many.stderr
    names = run_fof(
        "learn", "solutions", "--demos", str(demo_file), "--k", "2", "--names", "a", "--out",
        str(out),
    )  # fmt: skip
    assert names.returncode == 2 and "--names must give 2" in names.stderr
    assert not out.exists() and not out.with_suffix(".npz").exists()
