"""The interaction dynamics, numpy only: the admittance law M_d ẍ + B_d ẋ + K_d (x − x_d) = F_ext (eq10)
and its discretisation, the closed-form mass-spring-damper, force profiles, the wrench, the virtual
wall and the compliant contact's closed form.

May import: numpy, scipy, ``sdlrun.choices`` and the rest of ``sdlrun.core``.
"""
