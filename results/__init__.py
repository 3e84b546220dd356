"""The committed study results as data (``study_full.json``); read them with :func:`handeye.experiments.study.load_results`."""
