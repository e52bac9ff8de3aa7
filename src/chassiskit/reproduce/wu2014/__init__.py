"""Paper A redone: Wu Long, "Hierarchical modeling and control of four-wheel-independent-vibration-
absorbing (4WIV) vehicle", J. Chongqing Univ. 37(4), 2014 (Table 1 vehicle, Table 2, Figs. 5-11).

:mod:`.table2` (every scheme on one road, laid out as Table 2; also ``chassiskit ride compare``),
:mod:`.runs` (the reproduction's runs), the studies :mod:`.experiment` (the paper's periods over
seeds), :mod:`.periods` (control period and latency), :mod:`.pareto` (comfort weight),
:mod:`.diagnosis` (the hierarchical scheme's stability and ablation), :mod:`.signals` (spectra),
:mod:`.ccode` (Fig. 5's cycles of the laws exported to C) and :mod:`.acceptance` (the hierarchical
scheme over a grid of roads); :mod:`.verdicts`, :mod:`.page` (the page's sections) and
:mod:`.figures` (drawn by :mod:`.plots` and :mod:`.study_plots`).
"""
