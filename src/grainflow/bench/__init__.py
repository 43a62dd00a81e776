"""grainflow.bench: the engine benchmark, apart from the engine it measures.

``harness`` builds the sheared bench bed and times ``grainflow.dem`` on it (each
run in its own process), ``lammps`` runs the same configuration through LAMMPS
for the ratio, ``lammps_data`` reads and writes the LAMMPS data files both
engines start from, ``cli`` is ``grainflow bench``.  See docs/benchmark.md.
"""
