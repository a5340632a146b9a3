"""``panto critical-speed``: analytic steady-state critical speed(s) for loss of contact."""

from __future__ import annotations

import argparse
import json
import math
import sys

from panto_ros.commands.simulate import add_parameter_options, parameters_from
from panto_ros.core.parameters import ParameterError
from panto_ros.core.theory import critical_speeds, natural_frequencies, resonance_speed_mps
from panto_ros.core.units import mps_to_kmh


def _kmh(v: float) -> float | str:
    return mps_to_kmh(v) if math.isfinite(v) else 'inf'


def main(argv: list[str]) -> int:
    """Entry point of ``panto critical-speed``."""
    parser = argparse.ArgumentParser(
        prog='panto critical-speed',
        description='Steady-state critical speed(s) for loss of contact (contact force '
                    'P = 1 + eps C(omega) sin(theta) reaching zero), natural frequencies.')
    parser.add_argument('--json', action='store_true', help='machine-readable output')
    add_parameter_options(parser)
    args = parser.parse_args(argv)
    try:
        params = parameters_from(args)
    except ParameterError as err:
        print(f'panto critical-speed: {err}', file=sys.stderr)
        return 2
    crit = critical_speeds(params)
    freqs = natural_frequencies(params)
    data = {
        'critical_speed_kmh': _kmh(crit.critical_speed_mps),
        'loss_of_contact_bands_kmh': [[_kmh(lo), _kmh(hi)] for lo, hi in crit.bands],
        'body_resonance_speed_kmh': _kmh(resonance_speed_mps(params)),
        'natural_frequencies_hz': {'contact_body': freqs.contact_body_hz,
                                   'flight_low': freqs.flight_low_hz,
                                   'flight_high': freqs.flight_high_hz},
    }
    if args.json:
        print(json.dumps(data))
        return 0
    print(f'critical speed (impact oscillation at every higher speed): '
          f'{data["critical_speed_kmh"]:.3f} km/h' if math.isfinite(crit.critical_speed_mps)
          else 'critical speed: none (contact holds at every speed)')
    for lo, hi in data['loss_of_contact_bands_kmh']:
        hi_text = f'{hi:.3f}' if isinstance(hi, float) else hi
        print(f'  steady loss of contact for {lo:.3f} .. {hi_text} km/h')
    print(f'body resonance in contact at {data["body_resonance_speed_kmh"]:.3f} km/h')
    print(f'natural frequencies: body in contact {freqs.contact_body_hz:.4f} Hz, free flight '
          f'{freqs.flight_low_hz:.4f} Hz and {freqs.flight_high_hz:.4f} Hz')
    return 0
