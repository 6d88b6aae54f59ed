"""Derive the flat coefficient array the kernels use from an :class:`Airframe`.

VQF's split: parameters (frozen, user-facing) → coefficients (derived once, here) →
state (mutable, in the simulator).  Batch runs stack one coefficient row per vehicle,
so a Monte Carlo set is just ``np.stack([derive(a, dt) for a in airframes])``.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from quadlab.constants import G0
from quadlab.dynamics import layout as L
from quadlab.dynamics.bench import Bench, PlantFaults
from quadlab.params.types import Airframe

__all__ = ["derive", "tf2_discretization"]


def tf2_discretization(gain: float, tau_m: float, tau_m_tau_e: float, h: float):
    """Exact zero-order-hold discretisation of thesis 2.61 over a step ``h`` (s).

    ``K / (a s² + c s + 1)`` with ``a = τm·τe``, ``c = τm``, as the state
    ``[ω, ω̇]``: ``ẋ = [[0, 1], [−1/a, −c/a]] x + [0, K/a] V``.  Its poles are at
    about −1/τm and −1/τe (−581 s⁻¹ and −1.98·10⁶ s⁻¹ for the thesis): explicit RK4
    would need h < 1.4 µs, the matrix exponential is exact and stable at any h.

    Returns
    -------
    phi : ndarray (2, 2)
    gamma : ndarray (2,)
    """
    a, c = tau_m_tau_e, tau_m
    m = np.zeros((3, 3))
    m[0, 1] = 1.0
    m[1, 0] = -1.0 / a
    m[1, 1] = -c / a
    m[1, 2] = gain / a
    e = expm(m * h)
    return e[:2, :2], e[:2, 2]


def derive(af: Airframe, dt: float, bench: Bench | None = None,
           faults: PlantFaults | None = None) -> np.ndarray:
    """Coefficient array (shape ``(NC,)``) for airframe ``af`` at physics step ``dt`` (s).

    ``bench`` mounts the vehicle on a test bench (its inertia and constraints);
    ``faults`` changes the true vehicle (centre-of-mass offset, weak motors).  Both are
    for the plant only: the controller's nominal coefficients use neither.
    """
    bench = bench or Bench()
    faults = faults or PlantFaults()
    c = np.zeros(L.NC)
    c[L.C_MASS] = af.body.mass_kg
    c[L.C_G] = G0
    j = af.body.inertia_tensor + np.diag(bench.inertia_kgm2)
    c[L.C_J : L.C_J + 9] = j.ravel()
    c[L.C_JINV : L.C_JINV + 9] = np.linalg.inv(j).ravel()
    c[L.C_KFT : L.C_KFT + 3] = af.body.drag_translational_Ns_m
    c[L.C_KFA : L.C_KFA + 3] = af.body.drag_rotational_Nms2
    r = af.rotors
    c[L.C_B] = r.thrust_coeff_N_s2
    c[L.C_D] = r.torque_coeff_Nm_s2
    c[L.C_JR] = r.inertia_kgm2
    pos = r.positions_m - np.asarray(faults.com_offset_m)  # moment arms about the true COM
    c[L.C_RX : L.C_RX + 4] = pos[:, 0]
    c[L.C_RY : L.C_RY + 4] = pos[:, 1]
    c[L.C_THRUST_SCALE : L.C_THRUST_SCALE + 4] = faults.motor_thrust_factor
    c[L.C_BENCH_MODE] = bench.code
    c[L.C_BENCH_AXIS] = 0.0 if bench.axis == "roll" else 1.0
    c[L.C_BENCH_FRIC : L.C_BENCH_FRIC + 3] = bench.friction_Nms_rad
    c[L.C_BIFILAR_K] = bench.bifilar_stiffness(af.body.mass_kg, G0) if bench.mode == "bifilar" else 0.0
    c[L.C_SPIN : L.C_SPIN + 4] = r.spin_sign
    m = af.motor
    c[L.C_MOTOR_MODEL] = 0.0 if m.model == "bldc" else 1.0
    c[L.C_KE] = m.ke_V_s_per_rad if m.model == "bldc" else 1.0 / m.gain_rad_s_per_V
    c[L.C_RM] = m.resistance_ohm
    c[L.C_I0] = m.no_load_current_A
    c[L.C_KTF] = m.gain_rad_s_per_V
    c[L.C_EFF] = m.efficiency
    if m.model == "tf2":
        ph, gh = tf2_discretization(m.gain_rad_s_per_V, m.tau_m_s, m.tau_m_tau_e_s2, dt / 2)
        pf, gf = tf2_discretization(m.gain_rad_s_per_V, m.tau_m_s, m.tau_m_tau_e_s2, dt)
        c[L.C_PHI_H : L.C_PHI_H + 4] = ph.ravel()
        c[L.C_GAM_H : L.C_GAM_H + 2] = gh
        c[L.C_PHI_F : L.C_PHI_F + 4] = pf.ravel()
        c[L.C_GAM_F : L.C_GAM_F + 2] = gf
    e = af.esc
    c[L.C_PWM_MIN] = e.pwm_min_us
    c[L.C_PWM_MAX] = e.pwm_max_us
    c[L.C_PWM_IDLE] = e.pwm_idle_us
    c[L.C_INV_PWM_SPAN] = 1.0 / (e.pwm_max_us - e.pwm_min_us)
    b = af.battery
    c[L.C_BATT_MODEL] = 0.0 if b.model == "lipo" else 1.0
    c[L.C_CELLS] = b.cells
    c[L.C_CAP] = b.capacity_C
    c[L.C_R0] = b.internal_resistance_ohm
    c[L.C_R1] = b.polarization_resistance_ohm
    c[L.C_TAU1] = b.polarization_time_s
    c[L.C_CUTOFF] = b.cutoff_cell_V
    c[L.C_AVIONICS] = b.avionics_current_A
    c[L.C_NOMINAL] = b.nominal_cell_V
    c[L.C_SOC0] = b.initial_soc
    c[L.C_DT] = dt
    if len(b.ocv_soc) > L.OCV_MAX:
        from quadlab.errors import ConfigError

        raise ConfigError(f"battery.ocv_soc: at most {L.OCV_MAX} break points, got {len(b.ocv_soc)}")
    n = len(b.ocv_soc)
    c[L.C_OCV_N] = n
    c[L.C_OCV_SOC : L.C_OCV_SOC + n] = b.ocv_soc
    c[L.C_OCV_V : L.C_OCV_V + n] = b.ocv_cell_V
    grid = np.linspace(0.0, 1.0, L.OCV_GRID + 1)
    c[L.C_OCV_TAB : L.C_OCV_TAB + L.OCV_GRID + 1] = np.interp(grid, b.ocv_soc, b.ocv_cell_V)
    c[L.C_INV_CAP] = 1.0 / b.capacity_C
    c[L.C_RC_DECAY] = math.exp(-dt / b.polarization_time_s)
    jr = r.inertia_kgm2
    c[L.C_MA] = c[L.C_KE] / (m.resistance_ohm * jr)
    c[L.C_MB] = c[L.C_KE] ** 2 / (m.resistance_ohm * jr)
    c[L.C_MD] = r.torque_coeff_Nm_s2 / jr
    c[L.C_MF] = c[L.C_KE] * m.no_load_current_A / jr
    c[L.C_HALF_INV_MD] = 0.5 / c[L.C_MD] if c[L.C_MD] > 0 else math.inf
    c[L.C_INV_MASS] = 1.0 / af.body.mass_kg
    c[L.C_INV_RM] = 1.0 / m.resistance_ohm
    c[L.C_INV_KE] = 1.0 / c[L.C_KE]
    c[L.C_INV_EFF] = 1.0 / m.efficiency
    return c
