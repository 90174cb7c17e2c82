"""``sdlrun evaluate-vision``: rendered frames scored against the simulator's truth (:mod:`.rendered`),
recorded RGB-D frames and bags (:mod:`.recorded`), real image pairs (:mod:`.pairs`).

Its import rules are those of :mod:`sdlrun.tasks`.
"""
