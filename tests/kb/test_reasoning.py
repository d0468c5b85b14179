"""Optional OWL consistency check (owlready2 + HermiT, which needs Java)."""

from __future__ import annotations

import shutil

import pytest

from fof_framework.kb import KnowledgeBase, ReasonerUnavailableError


def test_missing_java_is_reported_clearly(kb: KnowledgeBase) -> None:
    with pytest.raises(ReasonerUnavailableError, match="Java runtime"):
        kb.check_consistency(java="/nonexistent/java")


@pytest.mark.skipif(shutil.which("java") is None, reason="HermiT needs a Java runtime")
def test_example_workcell_is_consistent(kb: KnowledgeBase) -> None:
    consistent, message = kb.check_consistency()
    assert consistent, message


@pytest.mark.skipif(shutil.which("java") is None, reason="HermiT needs a Java runtime")
def test_inconsistency_is_detected(kb: KnowledgeBase) -> None:
    # An individual of owl:Nothing is the smallest contradiction HermiT must reject.
    kb.load_data(
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "@prefix ex: <http://example.org/x#> .\n"
        "ex:impossible a owl:Nothing ."
    )
    consistent, message = kb.check_consistency()
    assert not consistent and "inconsistent" in message
