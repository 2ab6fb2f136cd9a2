"""A study's directory: one JSON row per finished run (``runs/<key>.json``), its result on
request (``runs/<key>.npz``, read back lazily with :func:`coop.load`), the study's definition
(``study.json``) and the table (``table.parquet``). A run whose row says ``ok`` is not run again
when the study is resumed in the same directory; a failed one is."""

from __future__ import annotations

import json
import math
import os
import pathlib
from typing import Any

from ..errors import ScenarioError

ROWS = "runs"


def _finite(x: Any) -> Any:
    """NaN and ±∞ as JSON null (json.dumps would write NaN, which is not JSON)."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    return x


class Store:
    def __init__(self, root: str | os.PathLike) -> None:
        self.root = pathlib.Path(root)
        if self.root.exists() and not self.root.is_dir():
            raise ScenarioError("out", f"{self.root} exists and is not a directory")
        (self.root / ROWS).mkdir(parents=True, exist_ok=True)
        if not os.access(self.root / ROWS, os.W_OK):
            raise ScenarioError("out", f"{self.root} is not writable")

    def row_path(self, key: str) -> pathlib.Path:
        return self.root / ROWS / f"{key}.json"

    def result_path(self, key: str) -> pathlib.Path:
        return self.root / ROWS / f"{key}.npz"

    def done(self, key: str, need_result: bool) -> dict | None:
        """The row of a run already finished well here (and its result, if one is needed)."""
        p = self.row_path(key)
        if not p.exists():
            return None
        try:
            row = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError):
            return None
        if row.get("status") != "ok" or (need_result and not self.result_path(key).exists()):
            return None
        return row

    def write_row(self, row: dict) -> None:
        """Atomically (a half-written row would read as a finished run)."""
        p = self.row_path(row["run"])
        tmp = p.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(_finite(row), allow_nan=False))
        tmp.replace(p)

    def write_result(self, key: str, result: Any) -> None:
        p = self.result_path(key)
        tmp = p.with_name(p.stem + ".tmp.npz")
        result.save(tmp)
        tmp.replace(p)

    def write_definition(self, definition: dict) -> None:
        (self.root / "study.json").write_text(json.dumps(_finite(definition), indent=1, allow_nan=False) + "\n")
