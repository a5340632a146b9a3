"""Loss-of-contact detection on constructed streams with known answers, and on the core."""

from __future__ import annotations

import pytest

from panto_ros.monitor import (
    ContactMonitor,
    ImpactRecord,
    LossDetector,
    MonitorConfig,
    StateRecord,
    analyse,
)

DT = 1e-3


def stream(flags: list[bool], impacts: list[ImpactRecord] = (), gap_m: float = 1e-4):
    """State records at 1 kHz with the given contact flags and impact counts."""
    times = [i.t_s for i in impacts]
    return [StateRecord(k * DT, k, flag, 120.0 if flag else 0.0, 0.0 if flag else gap_m * k,
                        10.0, sum(1 for t in times if t <= k * DT))
            for k, flag in enumerate(flags)]


def feed(states, impacts, states_first: bool = False, config: MonitorConfig | None = None):
    monitor = ContactMonitor(config)
    losses = []
    if states_first:
        for s in states:
            losses += monitor.add_state(s).losses
        for i in impacts:
            losses += monitor.add_impact(i).losses
    else:
        pending = list(impacts)
        for s in states:
            while pending and pending[0].t_s <= s.t_s:
                losses += monitor.add_impact(pending.pop(0)).losses
            losses += monitor.add_state(s).losses
    return monitor, losses


def test_flight_ended_by_a_sticking_impact():
    # contact 0..99, flight from sample 100 to 149, impact at 0.1495 s, contact again
    flags = [True] * 100 + [False] * 50 + [True] * 50
    impacts = [ImpactRecord(0, 0.1495, 0.02, rebound=False)]
    _, losses = feed(stream(flags, impacts), impacts)
    assert len(losses) == 1
    loss = losses[0]
    assert loss.start_s == pytest.approx(0.100) and loss.end_s == 0.1495
    assert loss.duration_s == pytest.approx(0.0495)
    assert loss.impacts == 1 and loss.max_approach_velocity_mps == 0.02
    assert loss.max_gap_m == pytest.approx(1e-4 * 149)
    assert loss.is_arc


def test_rebounds_split_a_flight_like_the_core():
    flags = [True] * 10 + [False] * 30 + [True] * 10
    impacts = [ImpactRecord(0, 0.0205, 0.1, rebound=True),
               ImpactRecord(1, 0.0305, 0.05, rebound=True),
               ImpactRecord(2, 0.0395, 0.01, rebound=False)]
    _, losses = feed(stream(flags, impacts), impacts)
    assert [(loss.start_s, loss.end_s) for loss in losses] == [
        (pytest.approx(0.010), 0.0205), (0.0205, 0.0305), (0.0305, 0.0395)]
    assert [loss.index for loss in losses] == [0, 1, 2]
    assert [loss.is_arc for loss in losses] == [True, True, True]


def test_arrival_order_does_not_matter():
    flags = [True] * 10 + [False] * 30 + [True] * 10
    impacts = [ImpactRecord(0, 0.0205, 0.1, rebound=True),
               ImpactRecord(1, 0.0395, 0.01, rebound=False)]
    _, in_order = feed(stream(flags, impacts), impacts)
    _, reversed_topics = feed(stream(flags, impacts), impacts, states_first=True)
    assert in_order == reversed_topics and len(in_order) == 2


def test_sub_sample_flight_and_min_duration():
    # the stream never shows the flight; only the gap-closure impact proves it
    flags = [True] * 20
    impacts = [ImpactRecord(0, 0.0104, 0.001, rebound=False)]
    _, losses = feed(stream(flags, impacts), impacts)
    assert len(losses) == 1
    assert losses[0].start_s == pytest.approx(0.010) and losses[0].end_s == 0.0104
    assert not losses[0].is_arc
    monitor, losses = feed(stream(flags, impacts), impacts,
                           config=MonitorConfig(min_loss_duration_s=0.001))
    assert losses == [] and monitor.detector.ignored == 1


def test_speed_change_impact_in_contact_is_not_a_loss():
    flags = [True] * 20
    impacts = [ImpactRecord(0, 0.0100, 0.001, rebound=False, gap_closure=False)]
    _, losses = feed(stream(flags, impacts), impacts)
    assert losses == []


def test_grazing_return_without_impact_ends_at_the_sample():
    detector = LossDetector()
    out = []
    for s in stream([True] * 5 + [False] * 5 + [True] * 5):
        out += detector.add_state(s)
    assert [(loss.start_s, loss.end_s, loss.impacts) for loss in out] == [
        (pytest.approx(0.005), pytest.approx(0.010), 0)]


def test_sequence_gaps_and_restart():
    states = stream([True] * 30)
    monitor = ContactMonitor()
    for s in states[:10] + states[13:20]:
        monitor.add_state(s)
    assert monitor.missing_samples == 3
    out = monitor.add_state(states[0])          # the simulator restarted
    assert out.restarted and monitor.missing_samples == 0 and monitor.restarts == 1


def test_lost_impacts_do_not_block_the_stream_forever():
    # every sample claims one impact that never arrives
    states = [StateRecord(k * DT, k, True, 120.0, 0.0, 0.0, 1) for k in range(3000)]
    monitor = ContactMonitor(MonitorConfig(max_held_samples=100))
    processed = []
    for s in states:
        monitor.add_state(s)
        processed.append(monitor.samples)
    assert processed[99] == 0 and processed[100] == 101     # held, then given up
    assert monitor.samples == 3000 and monitor.impacts_given_up == 1


@pytest.mark.parametrize('kmh', [10.0, 40.0])
def test_losses_of_the_core_run_are_found_exactly(kmh):
    from panto_ros.core.parameters import PantographParameters
    from panto_ros.core.run import simulate
    from panto_ros.monitor.records import impact_record

    run = simulate(PantographParameters(), kmh / 3.6, 3.0)
    s = run.sample_uniform(DT)
    losses, _ = analyse(s.t_s, s.in_contact, s.contact_force_n,
                        [impact_record(i) for i in run.impacts], gap_m=s.gap_m)
    core = run.contact_losses()
    ended = [c for c in core if c[1] < 3.0]        # the monitor reports ended losses only
    assert len(losses) == len(ended) > 0
    # a loss starting at a separation is seen at the next sample; all else is exact
    for loss, (start, end) in zip(losses, ended):
        assert loss.end_s == end
        assert start <= loss.start_s <= start + DT
