"""Experiments with ground truth: noise model and measurements, pose designs, trials, the simulated
protocol, the method comparison, the accuracy study and protocol planning.

Modules: ``noise`` (the noise model and the measurement chain; its bounds in ``noise_bounds``),
``designs``, ``trials``, ``simulate``, ``compare``; ``study`` (the sweep; its cells in ``study_cells``,
its results file, summaries and drift check in ``study_results``); ``planning`` (the prediction; the
achievable table in ``planning_table``, reading it in ``planning_advice``).  ``study`` and
``planning`` re-export the names of their parts."""
