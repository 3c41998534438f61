"""Base models and the shared pieces of every request and response.

* :class:`StrictModel` — requests: frozen, unknown fields rejected, NaN/Infinity rejected;
  their schemas state a field's default as ``x-default`` (:data:`DEFAULT_KEY`), not ``default``.
* :class:`OutModel` — responses; :class:`ErrorBody` — every error answer.
* :class:`SpeedRange` — ``{"start_rpm", "stop_rpm", "points"}``, mapped to rad/s for the core.
* :class:`Sanitiser` — turns core arrays into JSON lists, replacing any non-finite number by
  ``null`` and remembering where, so that a response never carries NaN/Infinity and says so.
* :func:`relation_error` — the 422 of a relation between fields (``start_rpm < stop_rpm``).

Every bound the code enforces on one field is stated in the OpenAPI document (``minimum``,
``maximum``, ``oneOf`` of the accepted forms), so that a client or a fuzzer generating from the
document sends only what is accepted. Relations between two numbers cannot be written in JSON
Schema; they are stated in the field descriptions and refused with ``type`` ``relation_error``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Annotated, Any

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    GetJsonSchemaHandler,
    model_validator,
)
from pydantic.json_schema import JsonSchemaValue
from pydantic_core import PydanticCustomError, core_schema

from rjcalc.model import rpm_to_rad_s

#: Hard cap on speeds in one range, whatever the settings (the settings' cap is usually lower).
ABSOLUTE_MAX_POINTS = 100_000
#: Slowest rotor speed [rpm]: below it a plain bearing carries no film worth modelling.
MIN_RPM = 1.0


def integral(value: Any) -> Any:
    """JSON Schema's ``integer`` includes ``2.0``: take a float without a fraction as its int
    (anything else goes on to strict validation: ``2.5``, ``true`` and ``"2"`` are refused)."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


#: The integer of request models: strict, but as JSON Schema defines integers.
Integer = Annotated[int, BeforeValidator(integral)]

#: ``type`` of the 422 for a relation between fields that JSON Schema cannot state.
RELATION_ERROR = "relation_error"


def relation_error(message: str) -> PydanticCustomError:
    """The validation error of a violated relation between fields (raise it in a model
    validator): answered 422 with ``type`` :data:`RELATION_ERROR` and ``message`` as ``msg``."""
    return PydanticCustomError(RELATION_ERROR, "{message}", {"message": message})


#: Where a request field's default value is stated in its JSON Schema. Not ``default``:
#: openapi-typescript (by default) types a property that has a ``default`` as always present,
#: which is right for a response and wrong for a request, so a body that leaves the field out
#: (the README's bearing body leaves out ``count``, ``film_model``, ...) would not type-check.
#: The web page reads the default from here.
DEFAULT_KEY = "x-default"


def absent_or_null(json_type: str) -> dict[str, Any]:
    """JSON Schema of a nullable field that one form of a ``oneOf`` leaves out: ``not`` its
    non-null type, so only null (or nothing) passes. Not ``{"type": "null"}``: openapi-fetch's
    request types drop a property whose only type is null, and then a body that holds the field
    as null (a preset's system sent back, as the README does) no longer type-checks."""
    return {"not": {"type": json_type}}


class StrictModel(BaseModel):
    """Base of every request model: immutable, no unknown fields, finite numbers only, and
    JSON types as the document states them (strict: ``true`` or ``"3000"`` is not a number)."""

    model_config = ConfigDict(frozen=True, extra="forbid", allow_inf_nan=False, strict=True)

    @classmethod
    def __get_pydantic_json_schema__(
        cls, schema: core_schema.CoreSchema, handler: GetJsonSchemaHandler
    ) -> JsonSchemaValue:
        """The model's JSON Schema with each field's ``default`` moved to :data:`DEFAULT_KEY`
        (after any ``json_schema_extra`` of the subclass)."""
        reference = handler(schema)
        resolved = handler.resolve_ref_schema(reference)
        for field in resolved.get("properties", {}).values():
            if "default" in field:
                field[DEFAULT_KEY] = field.pop("default")
        return reference


class OutModel(BaseModel):
    """Base of every response model."""

    model_config = ConfigDict(frozen=True)


class ErrorItem(OutModel):
    """One problem: where (``loc``, the JSON path of the offending field), what, and its kind."""

    loc: list[str | int]
    msg: str
    type: str


class ErrorBody(OutModel):
    """The body of every error answer (:mod:`rjcalc_service.errors`)."""

    detail: list[ErrorItem]
    request_id: str | None = Field(description="Quote it when reporting a problem")


class SpeedRange(StrictModel):
    """An evenly spaced rotor speed range ``start_rpm .. stop_rpm`` with ``points`` speeds."""

    start_rpm: float = Field(ge=MIN_RPM, description="First rotor speed [rpm]")
    stop_rpm: float = Field(ge=MIN_RPM, description="Last rotor speed [rpm], > start_rpm")
    points: Integer = Field(
        ge=2, le=ABSOLUTE_MAX_POINTS, description="Number of speeds (the service caps it further)"
    )

    @model_validator(mode="after")
    def _ordered(self) -> SpeedRange:
        if not self.start_rpm < self.stop_rpm:
            raise relation_error(
                f"speed.stop_rpm ({self.stop_rpm}) must be greater than "
                f"speed.start_rpm ({self.start_rpm})"
            )
        if not np.all(np.diff(self.rad_s()) > 0.0):
            raise relation_error(
                f"speed: {self.points} points between {self.start_rpm} and {self.stop_rpm} rpm "
                "are not distinct in floating point; widen the range or take fewer points"
            )
        return self

    def rpm(self) -> np.ndarray:
        """The speeds [rpm], shape (points,)."""
        return np.linspace(self.start_rpm, self.stop_rpm, self.points)

    def rad_s(self) -> np.ndarray:
        """The speeds as angular velocities [rad/s], shape (points,)."""
        return np.asarray(rpm_to_rad_s(self.rpm()))


def optional(values: Iterable[float] | np.ndarray) -> list[float | None]:
    """A 1-D array as a list with NaN as ``None``: for columns where NaN means "none" by
    definition (documented on the field), not a numerical failure. Infinities count as none
    too, so no non-finite number is sent."""
    arr = np.asarray(values, dtype=float).ravel()
    return [float(v) if math.isfinite(v) else None for v in arr]


class Sanitiser:
    """Converts core numbers to JSON-safe values, recording fields that held non-finite ones."""

    def __init__(self) -> None:
        self.flagged: list[str] = []

    def _flag(self, field: str) -> None:
        if field not in self.flagged:
            self.flagged.append(field)

    def scalar(self, field: str, value: float | None) -> float | None:
        """``value`` as a float, or ``None`` (flagged) when it is NaN/Infinity."""
        if value is None:
            return None
        out = float(value)
        if not math.isfinite(out):
            self._flag(field)
            return None
        return out

    def array(self, field: str, values: Iterable[float] | np.ndarray) -> list[float | None]:
        """A 1-D array as a list, non-finite entries replaced by ``None`` (flagged)."""
        arr = np.asarray(values, dtype=float).ravel()
        finite = np.isfinite(arr)
        if finite.all():
            return arr.tolist()
        self._flag(field)
        return [float(v) if ok else None for v, ok in zip(arr, finite, strict=True)]

    def warnings(self) -> list[str]:
        """One warning per flagged field (empty when every number was finite)."""
        return [
            f"non_finite: `{field}` held values that are not finite numbers; sent as null"
            for field in self.flagged
        ]
