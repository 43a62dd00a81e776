# Conda environment of every rule: the grainflow package and its dependencies.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python >=3.10,<3.14
  - pip
  - pip:
      - -e ../..
