"""grainflow.theory: the paper's theory, as functions of documented units.

- :mod:`~grainflow.theory.kinetic`: kinetic theory of 2D inelastic disks
  (pressure, viscosities, conductivity, dissipation) and G(nu) (CS, FV, Luding,
  measured).
- :mod:`~grainflow.theory.order_parameter`: [FF]/[GL1] local rate, uniform
  branches, the q functions of the constitutive relation.
- :mod:`~grainflow.theory.spectral`: cosine (DCT-II) pseudo-spectral tools.
- :mod:`~grainflow.theory.continuum`: ETD1 solver of [GL1] to a stationary
  state and the deep-run solve with D fitted to MD (``grainflow continuum solve``).
"""
