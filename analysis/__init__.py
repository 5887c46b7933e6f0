"""Statistics, figures and reports over a results folder written by ``python -m teaming.run``.

Downward from the command lines: ``report``, ``seeds``, ``stats``, ``figures``,
``timeline`` (CLIs) <- ``verdicts`` (the paper's outcomes on a study), ``tables``
(stats.csv / stats.md) <- ``study_analysis`` (every table of one folder, once) <-
``anova`` (rm-ANOVA, post-hoc), ``collisions`` (collided-trial breakdown) <- ``load``
(the folder and its manifest), ``text``, ``document``. Nothing is imported here:
pingouin and statsmodels take seconds to load.
"""
