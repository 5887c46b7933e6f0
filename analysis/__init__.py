"""Statistics, figures and reports over a results folder written by ``python -m teaming.run``.

Downward from the command lines: ``replicate``, ``report``, ``seeds``, ``stats``, ``figures``,
``timeline`` (CLIs) <- ``replication`` (the outcomes pooled over replicated studies),
``verdicts`` (the paper's outcomes on a study), ``tables`` (stats.csv / stats.md) <-
``protocol`` (the paper's three conditions, measure sets and exclusion) <- ``equivalence``
(TOST and power for the nulls), ``study_analysis`` (every table of one folder, once) <-
``anova`` (rm-ANOVA, post-hoc), ``collisions`` (collided-trial breakdown) <- ``load``
(the folder and its manifest), ``text``, ``document``. Over a safety evaluation's folder,
``safety_table`` and ``closest_approach`` (CLIs) <- ``safety_folder`` <- ``replicates_folder``.
Nothing is imported here:
pingouin and statsmodels take seconds to load.
"""
