# Conda environment for rules run with --use-conda: installs this package from the checkout.
channels:
  - conda-forge
dependencies:
  - python>=3.11
  - pip
  - pip:
      - -e ../..
