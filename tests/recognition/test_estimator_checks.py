"""scikit-learn's estimator checks on the classifier and the contact segmenter (issue 9).

Strict: a check declared as an expected failure (``segmentation.expected_failed_checks``,
each with its reason) must fail, and every other check must pass, so both a conformance
regression and a stale declaration fail this test. Checks that sklearn itself skips for
the environment (no pandas, ``SCIPY_ARRAY_API`` unset) show as skipped.
"""

from __future__ import annotations

from typing import Any

from sklearn.utils.estimator_checks import parametrize_with_checks

from fof_framework.recognition.classifier import EXPECTED_FAILED_CHECKS, SkillClassifier
from fof_framework.recognition.segmentation import ContactSegmenter, expected_failed_checks

# Random data of the checks (uniform in [0, 3), normal around 100 …) is in contact somewhere
# at a 1 N / 1 Nm threshold; min_gap = 0 keeps separate contacts apart, so the two checks
# the segmenter cannot pass (sample order, subsets) really exercise the time dependence.
GENERIC = {
    "force_columns": (0,),
    "torque_columns": (1,),
    "force_threshold": 1.0,
    "torque_threshold": 1.0,
    "min_gap": 0.0,
}

ESTIMATORS = [
    SkillClassifier(),
    SkillClassifier(probability=True),
    ContactSegmenter(),  # the (N, 15) sample layout of thesis Eq. 3.3
    ContactSegmenter(**GENERIC),
]


def _expected_failures(estimator: Any) -> dict[str, str]:
    if isinstance(estimator, ContactSegmenter):
        return expected_failed_checks(estimator)
    return dict(EXPECTED_FAILED_CHECKS)


@parametrize_with_checks(ESTIMATORS, expected_failed_checks=_expected_failures, xfail_strict=True)
def test_sklearn_estimator_conventions(estimator: Any, check: Any) -> None:
    check(estimator)


def test_every_declared_failure_has_a_reason() -> None:
    for estimator in ESTIMATORS[2:]:
        declared = expected_failed_checks(estimator)
        assert declared and all(reason.strip() for reason in declared.values())
    assert len(expected_failed_checks(ContactSegmenter(**GENERIC))) == 2
