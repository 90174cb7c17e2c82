"""numpy/scipy-only math core: admittance law, closed-form models, frames, metrics.

Nothing here imports a simulator, OpenCV, OMPL or pinocchio (a test checks it).
"""
