"""panto plot / sweep / report: what they write and how they refuse bad input."""

from __future__ import annotations

import base64
import json
import re

from panto_ros.commands import plot, report, sweep
from panto_ros.core.output import write_result

from .analysis_helpers import core_result


def test_panto_sweep_writes_tables_summary_and_diagrams(tmp_path, capsys):
    out = tmp_path / 'sweep'
    code = sweep.main(['--from-kmh', '20', '--to-kmh', '30', '--step-kmh', '5',
                       '--duration', '2', '--workers', '1', '--no-progress', '--out', str(out)])
    assert code == 0
    printed = capsys.readouterr().out
    assert 'analytic critical speed 25.495 km/h' in printed
    assert 'independent: onset 30 km/h (none at 25)' in printed
    for name in ('points.csv', 'section.csv', 'impacts.csv', 'sweep.json', 'bifurcation.png',
                 'bifurcation.svg', 'loss_ratio.png', 'loss_ratio.svg'):
        assert (out / name).is_file(), name
        assert str(out / name).removesuffix('.svg') in printed or name.endswith('.svg')
    summary = json.loads((out / 'sweep.json').read_text())
    assert summary['by_value'][0]['onset_independent_kmh'] == 30.0
    assert summary['n_points'] == 3 * 3


def test_panto_sweep_with_a_second_parameter_draws_a_stability_map(tmp_path):
    out = tmp_path / 'map'
    code = sweep.main(['--from-kmh', '20', '--to-kmh', '30', '--step-kmh', '10',
                       '--duration', '1', '--workers', '1', '--no-progress',
                       '--branches', 'independent', '--param', 'restitution',
                       '--values', '0.2,0.6', '--out', str(out)])
    assert code == 0
    assert (out / 'stability_map.png').is_file() and not (out / 'bifurcation.png').exists()


def test_panto_sweep_refuses_bad_options_with_exit_code_2(tmp_path, capsys):
    assert sweep.main(['--step-kmh', '0', '--out', str(tmp_path)]) == 2
    assert 'step' in capsys.readouterr().err
    assert sweep.main(['--branches', 'sideways', '--out', str(tmp_path)]) == 2
    assert sweep.main(['--param', 'restitution', '--out', str(tmp_path)]) == 2
    assert sweep.main(['--restitution', '2', '--out', str(tmp_path)]) == 2


def test_panto_plot_draws_the_figure_2_kinds_of_a_simulate_directory(tmp_path, capsys):
    write_result(core_result(40.0, 3.0), tmp_path / 'run', 1e-3)
    code = plot.main([str(tmp_path / 'run'), '--out', str(tmp_path / 'plots'),
                      '--window-2a', '0:0.1'])
    assert code == 0
    captured = capsys.readouterr()
    for name in ('overview', 'figure2a', 'figure2b', 'figure2c'):
        for ext in ('png', 'svg'):
            assert (tmp_path / 'plots' / f'{name}.{ext}').is_file()
    assert str(tmp_path / 'plots' / 'figure2b.png') in captured.out


def test_panto_plot_says_when_a_kind_has_no_default_window(tmp_path, capsys):
    write_result(core_result(10.0, 1.0), tmp_path / 'run', 1e-3)
    assert plot.main([str(tmp_path / 'run'), '--out', str(tmp_path / 'p')]) == 0
    assert 'no default window for (b)' in capsys.readouterr().err
    assert (tmp_path / 'p' / 'figure2a.png').is_file()
    assert not (tmp_path / 'p' / 'figure2b.png').exists()


def test_panto_plot_refuses_what_is_not_a_run(tmp_path, capsys):
    assert plot.main([str(tmp_path), '--out', str(tmp_path / 'p')]) == 2
    assert 'neither a bag' in capsys.readouterr().err


def test_panto_report_is_one_self_contained_html_file(tmp_path):
    write_result(core_result(40.0, 2.0), tmp_path / 'run', 1e-3)
    assert sweep.main(['--from-kmh', '20', '--to-kmh', '40', '--step-kmh', '10',
                       '--duration', '1', '--workers', '1', '--no-progress', '--no-figures',
                       '--out', str(tmp_path / 'sweep')]) == 0
    out = tmp_path / 'report.html'
    assert report.main([str(tmp_path / 'run'), str(tmp_path / 'sweep'), '--out', str(out)]) == 0
    text = out.read_text()
    assert not re.search(r'(src|href)="(?!data:)', text)  # nothing outside the file
    images = re.findall(r'src="data:image/png;base64,([^"]+)"', text)
    assert len(images) >= 5
    assert all(base64.b64decode(i)[:4] == b'\x89PNG' for i in images)
    assert 'analytic critical speed [km/h]' in text and '25.5' in text
    assert 'Bifurcation diagram' in text and 'Figure 2(b) kind' in text
