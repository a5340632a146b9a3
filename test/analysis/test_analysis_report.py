"""The HTML report is one self-contained page built from what it is given."""

from __future__ import annotations

import re

from panto_ros.analysis import report as R

from .analysis_helpers import PARAMS, core_run


def test_render_html_escapes_text_and_embeds_figures_as_data_uris():
    sec = R.Section('A <run>', text='x < y & z', tables=[('T', [('k<', 'v>')])],
                    figures=[('fig', b'\x89PNG\r\n\x1a\nfake')])
    page = R.render_html('Title & more', [sec])
    assert '<h2>A &lt;run&gt;</h2>' in page and 'x &lt; y &amp; z' in page
    assert '<th>k&lt;</th><td>v&gt;</td>' in page
    assert 'src="data:image/png;base64,iVBORw0KGgpmYWtl"' in page
    assert not re.search(r'<(script|link)\b', page)


def test_the_parameter_table_names_units_and_the_analytic_critical_speed():
    rows = dict(R.parameter_rows(PARAMS))
    assert rows['pantograph_stiffness_n_per_m [N/m]'] == '1.5e+04'
    assert rows['analytic critical speed [km/h]'] == '25.5'


def test_a_run_section_summarises_the_run_and_has_its_figures():
    sec = R.run_section(core_run(40.0, 2.0), 'run')
    tables = dict(sec.tables)
    whole = dict(tables['Whole run'])
    assert int(whole['n impacts']) > 100
    assert dict(tables['Onset of impact oscillation'])['analytic critical speed [km/h]'] == '25.5'
    captions = [c for c, _ in sec.figures]
    assert captions[0] == 'Overview of the run'
    assert any(c.startswith('Figure 2(b) kind') for c in captions)
    assert all(png[:4] == b'\x89PNG' for _, png in sec.figures)
