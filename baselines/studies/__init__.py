"""The study framework every study of ``baselines`` and ``train`` is built on, one idea per module:

- :mod:`~baselines.studies.units`: a study's independent units, run serially or on Ray, each
  stored as it ends, so that a rerun computes only what is missing (``--backend``,
  ``--address``: :func:`~baselines.studies.units.add_unit_arguments`);
- :mod:`~baselines.studies.aggregate`: aggregation over runs as the field reports it (mean +-
  sd; the IQM with stratified bootstrap intervals, bands and the probability of improvement);
- :mod:`~baselines.studies.tables`: the outputs (CSV, Markdown printed and written, figures).

A study is then a short module of its own: its units, the function that computes one, and its
table (e.g. ``train.study_assist``, ``baselines.ballistic.sweep``).
"""
