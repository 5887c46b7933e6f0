"""Seeing a trial: the GUI viewer, the headless recorder, the overlay they draw, video files.

Above the episode: the viewer and the recorder are ``on_tick`` callbacks of
``teaming.episode.run_trial`` and read its ``Tick``; rendering the PyBullet scene
itself (cameras, frames) is ``teaming.sim.render``'s. ``python -m teaming.view``
is the command line.
"""
