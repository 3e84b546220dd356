"""One TOML table of ``dataset.toml`` and where it is, with typed getters whose refusals name the place.

This module owns :class:`Table`: every key the data-set loader reads goes through it, so every refusal reads
``<file>: [<table>] key '<key>': expected …, got …`` and an unknown key is named with the nearest known one.
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path

from .pose_rows import DatasetError


class Table:
    """One TOML table and where it is, for messages ``<file>: [<table>] key '<key>': expected …, got …``."""

    def __init__(self, doc: dict, file: Path, name: str | None):
        self.doc, self.file, self.name = doc, file, name

    def where(self, key: str | None = None) -> str:
        table = f" [{self.name}]" if self.name else ""
        return f"{self.file}:{table}" + (f" key '{key}'" if key else "")

    def check_keys(self, known: tuple[str, ...], required: tuple[str, ...], context: str = "") -> None:
        for key in self.doc:
            if key not in known:
                close = difflib.get_close_matches(key, known, n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                raise DatasetError(f"{self.where()} unknown key '{key}'{hint}; known keys{context}: {', '.join(known)}")
        missing = [k for k in required if k not in self.doc]
        if missing:
            raise DatasetError(f"{self.where()} missing required key '{missing[0]}'{context}; required: {', '.join(required)}")

    def got(self, value: object) -> str:
        return f"got {value!r} ({type(value).__name__})"

    def string(self, key: str, default: object = ...) -> str:
        value = self.doc.get(key, default)
        if value is ... or not isinstance(value, str):
            raise DatasetError(f"{self.where(key)}: expected a string, {self.got(value)}")
        return value

    def enum(self, key: str, allowed: tuple[str, ...]) -> str:
        value = self.doc.get(key)
        if not isinstance(value, str) or value not in allowed:
            raise DatasetError(f"{self.where(key)}: expected one of {', '.join(map(repr, allowed))}, {self.got(value)}")
        return value

    def number(self, key: str, *, positive: bool = False) -> float:
        value = self.doc.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or (positive and value <= 0):
            raise DatasetError(f"{self.where(key)}: expected a {'positive ' if positive else ''}finite number, {self.got(value)}")
        return float(value)

    def vector(self, key: str, n: int | None = None) -> list[float]:
        value = self.doc.get(key)
        ok = isinstance(value, list) and (n is None or len(value) == n) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in value)
        if not ok:
            count = f"{n} " if n else ""
            raise DatasetError(f"{self.where(key)}: expected a list of {count}finite numbers, {self.got(value)}")
        return [float(x) for x in value]

    def int_pair(self, key: str, what: str, minimum: int = 2) -> tuple[int, int]:
        value = self.doc.get(key)
        if not (isinstance(value, list) and len(value) == 2
                and all(isinstance(x, int) and not isinstance(x, bool) and x >= minimum for x in value)):
            raise DatasetError(f"{self.where(key)}: expected [{what}], two integers ≥ {minimum}, {self.got(value)}")
        return (value[0], value[1])

    def table(self, key: str) -> Table | None:
        value = self.doc.get(key)
        if value is None:
            return None
        if not isinstance(value, dict):
            raise DatasetError(f"{self.where(key)}: expected a table [{key}], {self.got(value)}")
        return Table(value, self.file, key if self.name is None else f"{self.name}.{key}")
