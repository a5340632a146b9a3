"""Model parameters (paper Table 1) in SI, their validation and the nondimensionalisation.

Nondimensionalisation (paper Eq. 3-5) lives here and only here: length d_s, time
sqrt(m_b / k_s), force k_s d_s. Coordinates are positive away from the contact line and
measured from the unloaded-spring reference, so the static state is x_b = 1,
x_e = x_t = (1 + kappa) / kappa and P = 1 (nondimensional), i.e. 4 mm, 12 mm, 120 N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

from panto_ros.core.units import mps_to_kmh


class ParameterError(ValueError):
    """A model parameter is outside its allowed range; the message names it."""


#: name -> (lower, upper, lower inclusive, upper inclusive, unit); the allowed ranges.
PARAMETER_RANGES: dict[str, tuple[float, float, bool, bool, str]] = {
    'strip_mass_kg': (0.0, math.inf, False, False, 'kg'),
    'body_mass_kg': (0.0, math.inf, False, False, 'kg'),
    'pantograph_stiffness_n_per_m': (0.0, math.inf, False, False, 'N/m'),
    'suspension_stiffness_n_per_m': (0.0, math.inf, False, False, 'N/m'),
    'corrugation_amplitude_m': (0.0, math.inf, True, False, 'm'),
    'corrugation_wavelength_m': (0.0, math.inf, False, False, 'm'),
    'suspension_preload_m': (0.0, math.inf, False, False, 'm'),
    'restitution': (0.0, 1.0, True, True, '1'),
}


def check_range(name: str, value: float) -> None:
    """Raise ParameterError unless ``value`` is finite and inside the range of ``name``."""
    low, high, low_incl, high_incl, unit = PARAMETER_RANGES[name]
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise ParameterError(f'{name} = {value!r} is not a number') from err
    lo_ok = number >= low if low_incl else number > low
    hi_ok = number <= high if high_incl else number < high
    if not math.isfinite(number) or not lo_ok or not hi_ok:
        left = '[' if low_incl else '('
        right = ']' if high_incl else ')'
        raise ParameterError(
            f'{name} = {value!r} {unit} is outside the allowed range '
            f'{left}{low:g}, {high:g}{right} (finite values only)')


#: restitution chosen from the Figure 2 evidence, see docs/restitution.md
DEFAULT_RESTITUTION = 0.2


@dataclass(frozen=True, slots=True)
class PantographParameters:
    """Physical parameters of the two-degree-of-freedom model, SI units (paper Table 1)."""

    strip_mass_kg: float = 10.0
    body_mass_kg: float = 3000.0
    pantograph_stiffness_n_per_m: float = 15000.0
    suspension_stiffness_n_per_m: float = 30000.0
    corrugation_amplitude_m: float = 0.25e-3
    corrugation_wavelength_m: float = 0.20
    suspension_preload_m: float = 4.0e-3
    restitution: float = DEFAULT_RESTITUTION

    def __post_init__(self) -> None:
        for field in fields(self):
            check_range(field.name, getattr(self, field.name))
            object.__setattr__(self, field.name, float(getattr(self, field.name)))

    def replace(self, **changes: float) -> PantographParameters:
        """Return a copy with some fields changed (validated again)."""
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        unknown = set(changes) - set(values)
        if unknown:
            raise ParameterError(f'unknown parameter(s): {", ".join(sorted(unknown))}')
        values.update(changes)
        return PantographParameters(**values)

    def as_dict(self) -> dict[str, float]:
        """Field name -> value, SI."""
        return {f.name: getattr(self, f.name) for f in fields(self)}

    @property
    def scales(self) -> Scales:
        """The characteristic scales and nondimensional groups of this parameter set."""
        return Scales.of(self)


@dataclass(frozen=True, slots=True)
class Scales:
    """Characteristic scales (SI) and nondimensional groups (paper Eq. 3-5)."""

    length_m: float
    time_s: float
    force_n: float
    mu: float
    kappa: float
    epsilon: float
    restitution: float
    wavelength_m: float

    @staticmethod
    def of(p: PantographParameters) -> Scales:
        """Scales of a parameter set."""
        return Scales(
            length_m=p.suspension_preload_m,
            time_s=math.sqrt(p.body_mass_kg / p.suspension_stiffness_n_per_m),
            force_n=p.suspension_stiffness_n_per_m * p.suspension_preload_m,
            mu=p.strip_mass_kg / p.body_mass_kg,
            kappa=p.pantograph_stiffness_n_per_m / p.suspension_stiffness_n_per_m,
            epsilon=p.corrugation_amplitude_m / p.suspension_preload_m,
            restitution=p.restitution,
            wavelength_m=p.corrugation_wavelength_m,
        )

    @property
    def velocity_mps(self) -> float:
        """Velocity scale d_s / T [m/s]."""
        return self.length_m / self.time_s

    @property
    def energy_j(self) -> float:
        """Energy scale k_s d_s^2 [J]."""
        return self.force_n * self.length_m

    @property
    def impulse_ns(self) -> float:
        """Impulse scale k_s d_s T [N s]."""
        return self.force_n * self.time_s

    @property
    def line_offset(self) -> float:
        """Nondimensional mean line position (1 + kappa) / kappa."""
        return (1.0 + self.kappa) / self.kappa

    def omega(self, speed_mps: float) -> float:
        """Nondimensional excitation frequency 2 pi V / lambda * sqrt(m_b / k_s)."""
        return 2.0 * math.pi * speed_mps / self.wavelength_m * self.time_s

    def speed_mps(self, omega: float) -> float:
        """Running speed [m/s] that gives the nondimensional excitation frequency omega."""
        return omega * self.wavelength_m / (2.0 * math.pi * self.time_s)

    def speed_kmh(self, omega: float) -> float:
        """Running speed [km/h] that gives the nondimensional excitation frequency omega."""
        return mps_to_kmh(self.speed_mps(omega))
