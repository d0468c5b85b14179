"""Package names imported on first use (PEP 562 module ``__getattr__``).

``fof_framework.kb``, ``.demo`` and ``.recognition`` export their main names from the
package, but importing the package (which happens whenever a submodule such as
``recognition.cli`` is imported) must not load rdflib, numpy or scikit-learn: the ``fof``
command line registers its commands without them (issue 9, "fast CLI").
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(
    package: str, exports: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``(__getattr__, __dir__)`` for ``package``, whose ``exports`` map a name to the
    submodule (relative to the package) that defines it. A name is imported on first use
    and then stored in the package, so later look-ups skip ``__getattr__``."""

    def __getattr__(name: str) -> Any:  # noqa: N807 (the module protocol's name)
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(sys.modules[package], name, value)
        return value

    def __dir__() -> list[str]:  # noqa: N807
        return sorted(set(vars(sys.modules[package])) | set(exports))

    return __getattr__, __dir__
