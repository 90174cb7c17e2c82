"""Sensor error models, numpy only: the wrist F/T sensor (noise, bias, drift, latency) and the depth
camera (noise, holes, quantisation).

May import: numpy, scipy, ``sdlrun.choices`` and the rest of ``sdlrun.core``.
"""
