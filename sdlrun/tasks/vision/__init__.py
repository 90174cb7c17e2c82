"""``sdlrun evaluate-vision``: rendered frames scored against the simulator's truth (:mod:`.rendered`),
recorded RGB-D frames and bags (:mod:`.recorded`), real image pairs (:mod:`.pairs`).

May import what :mod:`sdlrun.tasks` may.
"""
