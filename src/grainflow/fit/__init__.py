"""grainflow.fit: constants of the theory from reduced files, with uncertainties.

Each fit module (thresholds, order_parameter, q_exponents, viscosity, gnu,
temperature, deep_stress) has a ``core(thin, deep, params)``; :mod:`driver`
runs it, bootstraps it over time blocks and writes ``fits/{name}.json``
(interfaces.md 4); :mod:`common` holds the weighted fits and the bootstrap;
``grainflow fit <what>`` is in :mod:`cli`, ``grainflow continuum solve`` in
:mod:`continuum_cli`; :mod:`ramps` reads the reduced ramps and relaxation
records (flowing steps, relaxation times) for the report and the figures.
"""
