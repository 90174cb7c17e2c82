"""Stability of the admittance loop in contact with a compliant environment, in discrete time at
the control rate. numpy only (the admittance's ZOH matrices come from :mod:`sdlrun.core.dynamics.admittance`).

One axis ξ along the contact normal (into the surface), about the equilibrium in contact. Per
control period T (physics step h = T / substeps), in the order the simulated loop runs them
(:mod:`sdlrun.control.loop`):

1. contact force (Kelvin–Voigt, linearised in contact):   F_k = −K_e ξ_k − D_e ξ̇_k
2. the wrist reading carries the distal mass m_s's inertia (the flange accelerates it), the
   sensor delays it by n = round(τ / T) periods, and the estimator adds back m_s times the
   acceleration *now* (backward difference): with ä_k = (ξ̇_k − ξ̇_{k−1}) / T,
       r_k = F_k − m_s ä_k,   u_k = r_{k−n} + m_s ä_k                           (z⁻ⁿ)
   so a delayed reading leaves m_s (ä_k − ä_{k−n}): acceleration feedback that destabilises a
   small M_d even in free space (K_e = 0).
3. first-order low-pass (α = 1 − exp(−2π f_c T)):           y_k = y_{k−1} + α (u_k − y_{k−1})
4. admittance (eq10) by exact ZOH:        [Δx, Δẋ]_k = A_d [Δx, Δẋ]_{k−1} + b_d y_k
5. Cartesian reference twist:             v_k = Δẋ_k + K_task (Δx_k − ξ_k)          (x_d constant)
6. joint-velocity PI, scaled by M(q) so that along ξ it is an acceleration command:
       e_k = v_k − ξ̇_k,  I_k = I_{k−1} + T e_k,  a_k = K_P e_k + K_I I_k
7. the actuation latency of d = round(latency / T) periods:  a_{k−d} acts
8. the arm along ξ, per physics step, semi-implicit Euler with the contact force implicit (what
   Bullet's soft contact with stiffness and damping amounts to; ODE/Bullet's ERP/CFM):
       ξ̇⁺ = ξ̇ + h (a + (−K_e ξ⁺ − D_e ξ̇⁺) / m_a),   ξ⁺ = ξ + h ξ̇⁺
   with m_a = 1 / (n_ξᵀ (J M⁻¹ Jᵀ)_vv n_ξ) the arm's operational-space mass along the normal.

Stacking the states gives z_{k+1} = Φ z_k; the closed loop is stable when the spectral radius of
Φ is below 1 — the roots of its characteristic polynomial det(z I − Φ), in which each delay is a
chain of z⁻¹. ``ideal_tracking=True`` replaces steps 5–8 by ξ_k = Δx_k (the tool sits at
x_cmd): the textbook admittance-against-a-spring loop M_d s² + B_d s + K_d + K_e e^{−sτ}.

Not modelled: the other axes and the rotation (coupling through J M⁻¹ Jᵀ), joint friction and
damping, torque limits, the sensor's noise, quantisation and sample-and-hold, the distal mass's
inertia compensation (exact with one physics step per period), the contact's unilaterality (a
linear loop that is unstable bounces in simulation), friction.

The signed margin is the relative distance to the boundary in K_e, |K_e* − K_e| / max(K_e*, K_e)
with K_e* the nearest stiffness at which the verdict changes, signed by the verdict: positive when
stable (1: stable for every stiffness up to ``K_E_MAX``; −1: unstable for every stiffness, or the
free-space loop unstable). A trial's verdict (:func:`analyse`) is the conjunction of its phases':
the free-space approach and retract (K_e = 0, on every axis the admittance moves, each with its
own operational-space mass) and the contact.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sdlrun.choices import Discretisation
from sdlrun.core.dynamics.admittance import AdmittanceGains, discrete_matrices

__all__ = ["K_E_MAX", "K_E_MIN", "ContactLoop", "StabilityVerdict", "analyse"]

#: the stiffness range searched for the boundary (N/m)
K_E_MIN, K_E_MAX = 1.0, 1.0e8
#: grid points per decade of the boundary search before bisection
_PER_DECADE = 12


@dataclass(frozen=True)
class ContactLoop:
    """The sampled loop of the module docstring. Gains along the contact normal; SI units."""

    M_d: float  # kg
    B_d: float  # N s/m
    K_d: float  # N/m
    K_e: float  # environment stiffness (N/m)
    D_e: float  # environment damping (N s/m)
    period_s: float  # control period T
    substeps: int = 1  # physics steps per period
    sensor_delay_periods: int = 0  # n
    actuation_delay_periods: int = 0  # d
    filter_alpha: float = 1.0  # low-pass α (1: no filter)
    task_gain_1_s: float = 30.0  # K_task
    kp_1_s: float = 300.0  # K_P
    ki_1_s2: float = 22500.0  # K_I
    arm_mass_kg: float = 5.0  # m_a
    sensor_mass_kg: float = 0.0  # m_s: the mass beyond the F/T sensor (gripper, fingers)
    contact_lag_periods: int = 0  # the engine's reaction reports the contact force this many periods late
    ideal_tracking: bool = False
    discretisation: Discretisation = Discretisation.ZOH

    def closed_loop_matrix(self) -> np.ndarray:
        """Φ (N, N) with z_{k+1} = Φ z_k, built column by column from :meth:`_period`."""
        n = self._size()
        Ad, bd = self._admittance()
        Phi = np.empty((n, n))
        for i in range(n):
            e = np.zeros(n)
            e[i] = 1.0
            Phi[:, i] = self._period(e, Ad, bd)
        return Phi

    def spectral_radius(self) -> float:
        return float(np.max(np.abs(np.linalg.eigvals(self.closed_loop_matrix()))))

    def characteristic_polynomial(self) -> np.ndarray:
        """Coefficients of det(z I − Φ), highest power first."""
        return np.real(np.poly(self.closed_loop_matrix()))

    def stable(self) -> bool:
        return self.spectral_radius() < 1.0 - 1e-9

    # --- the loop ----------------------------------------------------------------------------
    def _size(self) -> int:
        plant = 0 if self.ideal_tracking else 4  # ξ, ξ̇, I, ξ̇ of the previous period
        return (2 + 1 + self.sensor_delay_periods + self.contact_lag_periods + plant
                + (0 if self.ideal_tracking else self.actuation_delay_periods))

    def _admittance(self) -> tuple[np.ndarray, np.ndarray]:
        g = AdmittanceGains.from_diagonal(self.M_d, self.B_d, self.K_d)
        Ad, bd = discrete_matrices(g, self.period_s, self.discretisation)
        return Ad[0], bd[0]

    def _period(self, z: np.ndarray, Ad: np.ndarray, bd: np.ndarray) -> np.ndarray:
        """One control period of the linear loop. z = [Δx, Δẋ, y, r-queue (n, oldest first),
        ξ, ξ̇, I, ξ̇_prev, a-queue (d, oldest first)] (the plant part absent with ideal tracking)."""
        nq, dq, lq = self.sensor_delay_periods, self.actuation_delay_periods, self.contact_lag_periods
        adm, y = z[0:2], z[2]
        fq = z[3:3 + nq]
        cq = z[3 + nq:3 + nq + lq]
        o = 3 + nq + lq
        if self.ideal_tracking:
            xi, xid = adm[0], adm[1]
            acc = 0.0
        else:
            xi, xid, integ, xid_prev = z[o:o + 4]
            aq = z[o + 4:]
            acc = (xid - xid_prev) / self.period_s
        force = -self.K_e * xi - self.D_e * xid  # 1. (the reading of this period's state)
        if lq:
            force, cq = cq[0], np.append(cq[1:], force)
        reading = force - self.sensor_mass_kg * acc  # 2.
        if nq:  # the queue shifts
            r_old, fq = fq[0], np.append(fq[1:], reading)
        else:
            r_old = reading
        u = r_old + self.sensor_mass_kg * acc
        y = y + self.filter_alpha * (u - y)  # 3.
        adm = Ad @ adm + bd * y  # 4.
        if self.ideal_tracking:
            return np.concatenate([adm, [y], fq, cq])
        v = adm[1] + self.task_gain_1_s * (adm[0] - xi)  # 5.
        e = v - xid  # 6.
        integ = integ + self.period_s * e
        a = self.kp_1_s * e + self.ki_1_s2 * integ
        if dq:  # 7.
            a_act, aq = aq[0], np.append(aq[1:], a)
        else:
            a_act = a
        h, m, K, D = self.period_s / self.substeps, self.arm_mass_kg, self.K_e, self.D_e
        xid_prev = xid
        for _ in range(self.substeps):  # 8. implicit contact force
            xid = (xid + h * a_act - h * K * xi / m) / (1.0 + h * h * K / m + h * D / m)
            xi = xi + h * xid
        return np.concatenate([adm, [y], fq, cq, [xi, xid, integ, xid_prev], aq])


@dataclass(frozen=True)
class StabilityVerdict:
    """The analytic verdict of one trial's loop: the conjunction of its phases' — the free-space
    approach and retract (K_e = 0) and the contact (K_e) — with the limiting phase named."""

    stable: bool
    spectral_radius: float  # the contact loop's (the free-space one's beside it)
    critical_stiffness_N_m: float  # K_e*: the nearest stiffness where the verdict changes (nan: none in range)
    margin: float  # signed relative distance to the boundary in K_e (module docstring); −1 when free space is unstable
    free_space_spectral_radius: float = float("nan")
    limiting_phase: str = ""  # "contact", "free space", "free space and contact"; "" when stable


def _free_space(loop: ContactLoop) -> ContactLoop:
    return replace(loop, K_e=0.0, D_e=0.0, contact_lag_periods=0)


def analyse(loop: ContactLoop, *, free_space: tuple[ContactLoop, ...] = ()) -> StabilityVerdict:
    """The trial's verdict (:class:`StabilityVerdict`): stable only when every free-space loop and the
    contact loop are; the nearest boundary in K_e of that conjunction and the signed margin.
    ``free_space``: the loops of the approach (one per axis the admittance moves, each with its own
    arm mass; their K_e is set to 0); default the contact loop's axis with K_e = 0."""
    rho = loop.spectral_radius()
    rho_free = max(_free_space(f).spectral_radius() for f in (free_space or (loop,)))
    contact_ok, free_ok = rho < 1.0 - 1e-9, rho_free < 1.0 - 1e-9
    stable = contact_ok and free_ok
    limiting = "" if stable else ("free space and contact" if not (contact_ok or free_ok)
                                  else "free space" if not free_ok else "contact")
    k_star = _nearest_boundary(loop, stable) if free_ok else float("nan")  # no K_e helps an unstable approach
    if np.isnan(k_star):
        margin = 1.0 if stable else -1.0
    else:  # signed by the verdict: the boundary may lie below K_e (unstable softer, stable stiffer)
        margin = (1.0 if stable else -1.0) * abs(k_star - loop.K_e) / max(k_star, loop.K_e)
    return StabilityVerdict(bool(stable), rho, k_star, float(margin), rho_free, limiting)


def _verdict(loop: ContactLoop, k_e: float) -> bool:
    return replace(loop, K_e=float(k_e)).stable()


def _nearest_boundary(loop: ContactLoop, stable_here: bool) -> float:
    """The stiffness nearest (in log) to ``loop.K_e`` where the verdict differs: a log grid over
    [K_E_MIN, K_E_MAX], then bisection in log K_e to 0.1 %."""
    k0 = min(max(loop.K_e, K_E_MIN), K_E_MAX)
    decades = np.log10(K_E_MAX / K_E_MIN)
    grid = np.logspace(np.log10(K_E_MIN), np.log10(K_E_MAX), int(decades * _PER_DECADE) + 1)
    below, above = grid[grid < k0][::-1], grid[grid > k0]
    best = np.nan
    for side in (below, above):
        prev = k0
        for k in side:
            if _verdict(loop, k) != stable_here:
                lo, hi = sorted((prev, k))
                lo_state = _verdict(loop, lo)
                while hi / lo > 1.001:
                    mid = np.sqrt(lo * hi)
                    if _verdict(loop, mid) == lo_state:
                        lo = mid
                    else:
                        hi = mid
                cand = np.sqrt(lo * hi)
                if np.isnan(best) or abs(np.log(cand / k0)) < abs(np.log(best / k0)):
                    best = cand
                break
            prev = k
    return float(best)
