"""coop's exception tree. The native module raises these (one mapping, in
``crates/coop_py/src/errors.rs``); no Rust panic reaches Python: it becomes InternalError."""

from __future__ import annotations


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
