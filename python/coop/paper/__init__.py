"""The papers' own scenarios and reproductions (see docs/reproductions/), by the name
``python -m coop reproduce`` takes (``-`` as ``_``): ``coop.paper.franchi`` is
``coop.algorithms.franchi.paper``. Each lives in its algorithm's folder and is found through
the registry, so a new algorithm's paper appears here without an edit."""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
from types import ModuleType


def _modules() -> dict[str, str]:
    from ..algorithms import papers

    return {name.replace("-", "_"): p.reproduce.partition(":")[0] for name, p in papers().items()}


def __getattr__(name: str) -> ModuleType:
    target = _modules().get(name)
    if target is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r} (papers: {', '.join(_modules())})")
    module = importlib.import_module(target)
    sys.modules[f"{__name__}.{name}"] = module
    globals()[name] = module
    return module


def __dir__() -> list[str]:
    return sorted(_modules())


class _PaperFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Lets ``import coop.paper.franchi`` work as ``from coop.paper import franchi`` does: the
    name is an alias of the module in the algorithm's folder, imported the first time."""

    def find_spec(self, fullname: str, path: object = None, target: object = None) -> importlib.machinery.ModuleSpec | None:
        head, _, name = fullname.rpartition(".")
        if head != __name__ or name not in _modules():
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        return __getattr__(spec.name.rpartition(".")[2])

    def exec_module(self, module: ModuleType) -> None:
        pass  # the aliased module ran when it was imported


if not any(isinstance(f, _PaperFinder) for f in sys.meta_path):
    sys.meta_path.append(_PaperFinder())
