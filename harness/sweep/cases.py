"""A sweep's cases: the grid's points and the listed cases, each with every seed, and
their stable ids.

Order: the grid's points first (the product of its axes in file order, the last axis
varying fastest), then the listed cases in file order; within each, the seeds in order,
so the seeds of one sea state are neighbours.  A listed case that does not set a swept key
has the base scenario's value there.

The case id is the first 16 hex digits of the SHA-256 of the canonical JSON of the case's
swept values (every swept key, sorted, typed as the scenario types them: ``2`` for a float
key is ``2.0``) and its seed: the same case has the same id in every run, on every
machine, whatever the order of the keys in the file; it keys the resume of a sweep
(:mod:`harness.sweep.table`).  What is common to all cases (the base scenario, the
duration, coupled or not) is the sweep's fingerprint instead (:func:`fingerprint`).
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence


@dataclass(frozen=True)
class Case:
    """One case: ``values`` by swept key (its effective values), ``seed`` (None when the
    input has no seed), the checked scenario it runs, and ``origin`` ("grid" or
    "sweep.cases[k]", for messages)."""

    case_id: str
    values: Mapping[str, object]
    seed: int | None
    scenario: object
    origin: str


def _canonical(data: object) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def case_id(values: Mapping[str, object], seed: int | None) -> str:
    """The stable id of the case with swept ``values`` and ``seed`` (module docstring)."""
    text = _canonical({"seed": seed, "values": dict(sorted(values.items()))})
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def fingerprint(data: Mapping[str, object]) -> str:
    """SHA-256 (hex) of what all cases of a sweep share (canonical JSON)."""
    return hashlib.sha256(_canonical(data).encode("utf-8")).hexdigest()


def grid_points(axes: Mapping[str, Sequence[object]]) -> list[dict[str, object]]:
    """The full grid: one dict per point, the last axis varying fastest ([{}] for none)."""
    keys = list(axes)
    return [dict(zip(keys, combination)) for combination in itertools.product(*axes.values())]


def expand(points: Sequence[tuple[str, Mapping[str, object]]], swept_keys: Sequence[str],
           base_values: Mapping[str, object], seeds: Sequence[int | None], seed_key: str | None,
           build: Callable[[dict[str, object], str], object]) -> list[Case]:
    """Every case: each ``(origin, changes)`` point with each seed.  ``build(changes,
    origin)`` returns the checked scenario of the changes (raising the sweep file's
    error); a case's values are its changes, else the base's value of each swept key.
    ValueError (with the origin) for two cases with the same id."""
    cases: list[Case] = []
    seen: dict[str, str] = {}
    for origin, changes in points:
        values = {key: changes.get(key, base_values.get(key)) for key in swept_keys}
        for seed in seeds:
            identity = case_id(values, seed)
            if identity in seen:
                raise ValueError(f"{origin} repeats a case of {seen[identity]}")
            seen[identity] = origin
            run = dict(changes)
            if seed_key is not None:
                run[seed_key] = seed
            cases.append(Case(identity, values, seed, build(run, origin), origin))
    return cases
