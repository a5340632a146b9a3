"""ROS parameter declarations with descriptors (ranges, units) and validation.

A node lists its parameters as ``ParamSpec``s. ``declare`` turns each into a
``ParameterDescriptor`` (unit in the description, ``FloatingPointRange`` /
``IntegerRange``) and declares it; ``check`` is the pure validation the node's on-set
callback calls, returning a reason or None. The model parameters come from the core's
``PARAMETER_RANGES`` so that the ROS ranges and the core's checks cannot drift apart.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.parameter import Parameter

from panto_ros.core.parameters import PARAMETER_RANGES, PantographParameters, ParameterError
from panto_ros.core.parameters import check_range as core_check_range

#: a finite stand-in for an unbounded range end (YAML and the wire have no inf everywhere)
UNBOUNDED = sys.float_info.max

#: what the Table 1 fields mean, for the descriptions
_MODEL_TEXT = {
    'strip_mass_kg': 'contact strip (pantograph head) mass m_e',
    'body_mass_kg': 'vehicle body mass m_b',
    'pantograph_stiffness_n_per_m': 'pantograph stiffness k_p',
    'suspension_stiffness_n_per_m': 'suspension stiffness k_s',
    'corrugation_amplitude_m': 'contact line corrugation amplitude a',
    'corrugation_wavelength_m': 'contact line corrugation wavelength lambda',
    'suspension_preload_m': 'suspension preload indentation d_s',
    'restitution': 'coefficient of restitution alpha of the impact law (paper Eq. 10)',
}


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One ROS parameter: name, default, unit, range and an optional extra check.

    Attributes:
        name: Parameter name.
        default: Default value; its Python type fixes the parameter type.
        description: What it is (the unit is appended).
        unit: Unit, e.g. 'm/s' ('' for none).
        low: Lower bound (inclusive for the descriptor), None for none.
        high: Upper bound (inclusive for the descriptor), None for none.
        extra: Extra validation returning a reason, or None when fine.
        runtime: Whether a change takes effect at once (else: documented by the node).
        array_of: Element type (float or str) of an array parameter.
    """

    name: str
    default: Any
    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    extra: Callable[[Any], str | None] | None = None
    runtime: bool = False
    array_of: type | None = None

    def descriptor(self) -> ParameterDescriptor:
        """The ParameterDescriptor of this parameter."""
        unit = f' [{self.unit}]' if self.unit else ''
        desc = ParameterDescriptor(name=self.name, description=f'{self.description}{unit}')
        if isinstance(self.default, bool):
            desc.type = ParameterType.PARAMETER_BOOL
        elif isinstance(self.default, int):
            desc.type = ParameterType.PARAMETER_INTEGER
            if self.low is not None or self.high is not None:
                desc.integer_range = [IntegerRange(
                    from_value=int(self.low if self.low is not None else -2**63),
                    to_value=int(self.high if self.high is not None else 2**63 - 1), step=0)]
        elif isinstance(self.default, float):
            desc.type = ParameterType.PARAMETER_DOUBLE
            if self.low is not None or self.high is not None:
                desc.floating_point_range = [FloatingPointRange(
                    from_value=float(self.low if self.low is not None else -UNBOUNDED),
                    to_value=float(self.high if self.high is not None else UNBOUNDED),
                    step=0.0)]
        elif isinstance(self.default, str):
            desc.type = ParameterType.PARAMETER_STRING
        elif self.array_of is float:
            desc.type = ParameterType.PARAMETER_DOUBLE_ARRAY
        elif self.array_of is str:
            desc.type = ParameterType.PARAMETER_STRING_ARRAY
        return desc

    def declared_value(self) -> Any:
        """What to pass to declare_parameter: the default, or the type of an empty array."""
        if self.array_of is not None and not self.default:
            return Parameter.Type.DOUBLE_ARRAY if self.array_of is float \
                else Parameter.Type.STRING_ARRAY
        return self.default

    def check(self, value: Any) -> str | None:
        """Why ``value`` is not acceptable, or None (type, finiteness, range, extra)."""
        if self.array_of is not None:
            items = list(value) if value is not None else []
            if not all(isinstance(v, self.array_of) for v in items):
                return f'{self.name} must be a list of {self.array_of.__name__}, got {value!r}'
            if self.array_of is float and not all(math.isfinite(v) for v in items):
                return f'{self.name} = {value!r} must hold finite values only'
            return self.extra(items) if self.extra is not None else None
        expected = type(self.default)
        if expected is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        if not isinstance(value, expected) or (expected is int and isinstance(value, bool)):
            return (f'{self.name} must be of type {expected.__name__}, '
                    f'got {type(value).__name__} {value!r}')
        if isinstance(value, float) and not math.isfinite(value):
            return f'{self.name} = {value!r} must be finite'
        unit = f' {self.unit}' if self.unit else ''
        if self.low is not None and value < self.low:
            return f'{self.name} = {value!r}{unit} is below the minimum {self.low:g}{unit}'
        if self.high is not None and value > self.high:
            return f'{self.name} = {value!r}{unit} is above the maximum {self.high:g}{unit}'
        return self.extra(value) if self.extra is not None else None


def _model_check(name: str) -> Callable[[Any], str | None]:
    def check(value: Any) -> str | None:
        try:
            core_check_range(name, value)
        except ParameterError as err:
            return str(err)
        return None
    return check


def model_specs() -> list[ParamSpec]:
    """ParamSpecs of the 8 model parameters (Table 1 + restitution), core ranges."""
    defaults = PantographParameters().as_dict()
    specs = []
    for name, (low, high, _low_incl, _high_incl, unit) in PARAMETER_RANGES.items():
        specs.append(ParamSpec(
            name=name, default=float(defaults[name]), description=_MODEL_TEXT[name],
            unit=unit, low=low, high=high if math.isfinite(high) else None,
            extra=_model_check(name)))
    return specs


def declare(node: Node, specs: Sequence[ParamSpec]) -> dict[str, Any]:
    """Declare every spec on ``node`` (overrides from --ros-args / YAML apply).

    Returns:
        Name -> value in effect.
    """
    node.declare_parameters('', [(s.name, s.declared_value(), s.descriptor()) for s in specs])
    values: dict[str, Any] = {}
    for s in specs:
        try:
            values[s.name] = node.get_parameter(s.name).value
        except ParameterUninitializedException:     # an array declared by type, not set
            values[s.name] = None
        if s.array_of is not None:
            values[s.name] = list(values[s.name]) if values[s.name] is not None else []
    return values


def check_all(specs: dict[str, ParamSpec], params: Iterable[Parameter]) -> str | None:
    """The first reason any of ``params`` is refused, or None (unknown names pass)."""
    for param in params:
        spec = specs.get(param.name)
        if spec is not None:
            reason = spec.check(param.value)
            if reason is not None:
                return reason
    return None


def set_parameters_result(node: Node, reason: str | None) -> SetParametersResult:
    """The on-set callback's answer: accepted, or refused for ``reason`` (logged as a warning).

    Args:
        node: The node whose parameters are being set (its logger reports a refusal).
        reason: Why the change is refused (e.g. from :func:`check_all`), or None to accept it.
    """
    if reason is not None:
        node.get_logger().warning(f'parameter change refused: {reason}')
        return SetParametersResult(successful=False, reason=reason)
    return SetParametersResult(successful=True)
