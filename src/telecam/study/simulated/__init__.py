"""The simulated user study: simulated participants in the loop with the MuJoCo workplace.

- :mod:`~telecam.study.simulated.styles`: how one participant differs from another (seeded);
- :mod:`~telecam.study.simulated.perception`, :mod:`~telecam.study.simulated.habits`,
  :mod:`~telecam.study.simulated.hand` and :mod:`~telecam.study.simulated.participant`: what a
  participant sees, wants and does, ten times a second (:mod:`~telecam.study.simulated.scene`:
  what passes between it and the runner);
- :mod:`~telecam.study.simulated.runner`: one trial (through the station's own workplace-camera
  bridge, :class:`telecam.camera.driver.CameraDriver`); :mod:`~telecam.study.simulated.sessions`:
  a participant's trials in worker processes; :mod:`~telecam.study.simulated.pipeline`:
  demonstrations, training, the study and its analysis (``telecam study``).

Its names are exported by :mod:`telecam.study` (imported on first use).
"""
