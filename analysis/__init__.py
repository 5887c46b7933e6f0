"""Statistics, figures and reports over a results folder written by ``python -m teaming.run``.

``load`` reads the folder, ``stats`` runs the paper's rm-ANOVA and post-hoc tests,
``collisions`` the collided-trial breakdown, ``tables`` writes stats.csv / stats.md,
``figures`` the box plots, ``report`` the page set against ``teaming.paper``.
Nothing is imported here: pingouin and statsmodels take seconds to load.
"""
