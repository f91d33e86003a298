"""Parameter dataclasses whose fields carry their FMI structured name, SI unit,
description and range checks as metadata (models.tether.tether_params, models.vessel.vessel_params).

:func:`parameter` declares a field; :func:`check_fields` runs the per-field checks
(raising :class:`~models.errors.ParameterError` naming the structured name);
:func:`with_structured_names` sets fields by structured name (``"wave.height"``), the
names FMUs, scenarios and error messages use.
"""
from __future__ import annotations

import math
from dataclasses import field, fields, replace
from typing import Mapping

from models.errors import ParameterError


def parameter(name: str, unit: str, description: str, default, **checks):
    """A dataclass field with its structured ``name``, ``unit``, ``description`` and
    checks: ``positive=True`` (> 0), ``minimum``, ``maximum`` (inclusive), ``below``
    (exclusive upper bound)."""
    return field(default=default, metadata=dict(name=name, unit=unit, description=description, **checks))


def check_fields(params) -> None:
    """Raise ParameterError naming the first field of ``params`` that is not of its
    type (bool, int, finite number) or breaks its declared range."""
    for f in fields(params):
        value, meta = getattr(params, f.name), f.metadata
        name = meta["name"]
        if f.type in ("bool", bool):
            if not isinstance(value, bool):
                raise ParameterError(name, f"must be true or false, got {value!r}")
            continue
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ParameterError(name, f"must be a number, got {value!r}")
        if not math.isfinite(value):
            raise ParameterError(name, f"must be finite, got {value!r}")
        if f.type in ("int", int) and int(value) != value:
            raise ParameterError(name, f"must be an integer, got {value!r}")
        if meta.get("positive") and not value > 0.0:
            raise ParameterError(name, f"must be > 0, got {value!r}")
        if "minimum" in meta and value < meta["minimum"]:
            raise ParameterError(name, f"must be >= {meta['minimum']:g}, got {value!r}")
        if "maximum" in meta and value > meta["maximum"]:
            raise ParameterError(name, f"must be <= {meta['maximum']:g}, got {value!r}")
        if "below" in meta and not value < meta["below"]:
            raise ParameterError(name, f"must be < {meta['below']:g}, got {value!r}")


def field_names(params_type) -> dict[str, str]:
    """Structured name → field name of a parameter dataclass (or instance)."""
    return {f.metadata["name"]: f.name for f in fields(params_type)}


def with_structured_names(params, values: Mapping[str, object] | None):
    """``params`` (a parameter dataclass instance) with ``values`` given by structured
    name; KeyError naming an unknown name."""
    names = field_names(params)
    changes = {}
    for name, value in (values or {}).items():
        if name not in names:
            raise KeyError(f"{type(params).__name__} has no parameter {name!r}")
        changes[names[name]] = value
    return replace(params, **changes)
