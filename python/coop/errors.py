"""coop's exception tree. The native module raises these (one mapping, in
``crates/coop_py/src/errors.rs``); no Rust panic reaches Python: it becomes InternalError."""

from __future__ import annotations

from typing import Any


class CoopError(Exception):
    """Base of every error coop raises."""


class ScenarioError(CoopError, ValueError):
    """A scenario that cannot run. ``field`` is the dotted path (``payload.mass_kg``),
    ``reason`` says why. Raised before anything runs."""

    def __init__(self, field: str, reason: str | None = None) -> None:
        if reason is None:  # a single message, e.g. from pickling
            field, _, reason = field.partition(": ")
        self.field = field
        self.reason = reason
        super().__init__(f"{field}: {reason}")

    def __reduce__(self):  # keep field and reason across processes (sweeps)
        return (type(self), (self.field, self.reason))


class RouteError(CoopError, RuntimeError):
    """An agent tried to address a robot that is not its neighbour."""


class WireError(CoopError, ValueError):
    """Bytes that are not a valid wire envelope."""


class InternalError(CoopError, RuntimeError):
    """A bug in coop's Rust core, caught at the boundary. Please report it."""


class NotRecorded(CoopError, AttributeError):
    """A result channel the scenario did not ask to record (see ``record.channels``)."""


class ResultFormatError(CoopError, ValueError):
    """A file that :func:`coop.load` cannot read as a saved result: not an ``.npz`` archive, or
    one that :meth:`coop.Result.save` did not write (the message names the file and what is
    missing)."""


# Reading a builder's arguments. The builders convert their arguments to plain Python numbers
# and lists (numpy scalars and arrays included) and refuse, as a ScenarioError naming the
# scenario field, what is not one: a float() that fails would raise a bare ValueError or
# TypeError that names nothing.

def _kind(x: object) -> str:
    return f"the string {x!r}" if isinstance(x, str) else f"{x!r} ({type(x).__name__})"


def _number(field: str, x: object) -> float:
    """``x`` as a float: any real number (Python's, numpy's, a 0-d array), not a bool or a string."""
    import numbers

    import numpy as np

    if isinstance(x, np.ndarray) and x.ndim == 0:
        x = x.item()
    if isinstance(x, numbers.Real) and not isinstance(x, (bool, np.bool_)):
        return float(x)
    raise ScenarioError(field, f"must be a number, got {_kind(x)}")


def _maybe_number(field: str, x: object) -> float | None:
    return None if x is None else _number(field, x)


def _whole(field: str, x: object, low: int | None = 0) -> int:
    """``x`` as an int: an integer (Python's or numpy's) or a float with no fraction, ≥ ``low``."""
    import numbers

    import numpy as np

    if isinstance(x, np.ndarray) and x.ndim == 0:
        x = x.item()
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise ScenarioError(field, f"must be a whole number, got {_kind(x)}")
    if isinstance(x, numbers.Integral):
        v = int(x)
    else:
        f = float(x)
        if not f.is_integer():
            raise ScenarioError(field, f"must be a whole number, got {f!r}")
        v = int(f)
    if low is not None and v < low:
        raise ScenarioError(field, f"must be ≥ {low}, got {v}")
    return v


def _numbers(field: str, xs: Any, length: int | None = None) -> list[float]:
    """A sequence (a list, a tuple, a numpy array) of numbers as a list of floats; ``length``
    checks its length."""
    import numpy as np

    if isinstance(xs, np.ndarray):
        xs = xs.tolist()
    if isinstance(xs, (str, bytes)) or not hasattr(xs, "__iter__"):
        what = f"{length} numbers" if length is not None else "a list of numbers"
        raise ScenarioError(field, f"must be {what}, got {_kind(xs)}")
    out = [_number(f"{field}[{i}]", x) for i, x in enumerate(xs)]
    if length is not None and len(out) != length:
        raise ScenarioError(field, f"must be {length} numbers, got {len(out)}")
    return out


def _rows(field: str, rows: Any, width: int) -> list[list[float]]:
    """A sequence of rows of ``width`` numbers (an (k, width) array, a list of pairs) as lists."""
    import numpy as np

    if isinstance(rows, np.ndarray):
        rows = rows.tolist()
    if isinstance(rows, (str, bytes)) or not hasattr(rows, "__iter__"):
        raise ScenarioError(field, f"must be a list of {width}-number rows, got {_kind(rows)}")
    return [_numbers(f"{field}[{i}]", r, width) for i, r in enumerate(rows)]
