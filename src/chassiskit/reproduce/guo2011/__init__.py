"""Paper B redone: Guo Konghui, Li Ning, Jing Lixin, "Calculation of vehicle kingpin positional
parameters based on steering test", Trans. CSAM 42(10), 2011 (Tables 2-3, Figs. 4-7).

:mod:`.runs` (the reproduction's runs, also ``chassiskit kingpin reproduce``), :mod:`.verdicts`,
:mod:`.page` (the page's sections) and :mod:`.figures` (drawn by :mod:`.plots`).
"""
