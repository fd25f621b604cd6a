# The software of every rule, for `snakemake --use-conda`: Python 3.11 and environment.lock, then
# cpgmlp itself from this checkout. Without --use-conda the rules run in the current environment
# (the project's .venv, which `make` builds from the same lock).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r ../../environment.lock
      - --no-deps -e ../..
