"""Analysis and design tools: Figure-2 plots, speed sweeps, reports (functional core).

Everything here reads data -- a bag, a ``panto simulate`` directory or core results --
never node internals. Modules:

* ``sources``: load a bag or a simulate directory into the same arrays (:class:`RunData`);
* ``figures``: the paper's Figure 2 kind and a ramp overview; each returns the Figure and
  the arrays it plotted;
* ``sweep``: speed sweeps (independent, up/down continuation, second parameter) on local
  processes or a Dask cluster; bifurcation diagram, loss ratio, stability map;
* ``report``: a self-contained HTML report.
"""
