"""Li-Po battery: open-circuit voltage vs state of charge, series resistance R0, one RC
polarisation branch (R1, τ1), capacity drawn by the motor currents.

``V_batt = cells·OCV(soc) − R0·I − V_rc``,  ``V̇_rc = (R1·I − V_rc)/τ1``,
``soc = soc0 − Q/C``,  ``Q̇ = I``.

The ESCs are modelled as ideal buck converters: motor ``i`` sees ``duty_i·V_batt`` and
draws ``duty_i·i_i`` from the pack.  For the bldc motor the currents are linear in
``V_batt``, so the loaded voltage has a closed form (no algebraic loop to iterate);
``model = "ideal"`` is a constant ``cells × nominal`` source (the thesis's 14.8 V).
"""

from __future__ import annotations

import numpy as np

from quadlab._jit import kernel, sqrt
from quadlab.dynamics import layout as L

__all__ = ["ocv_cell", "soc_of", "terminal_voltage", "loaded_voltage", "battery_update", "soc_at_cell_voltage"]


@kernel(inline=True)
def ocv_cell(c, soc):
    """Open-circuit cell voltage (V) at state of charge ``soc`` (clamped at 1; below 0,
    i.e. past empty, it keeps falling with the table's first slope).

    Linear interpolation of the airframe's table, read from its resampling on a uniform
    1 % grid (exact for break points on that grid, as the shipped tables are).
    """
    if soc < 0.0:  # past empty: keep falling with the first segment's slope
        v0 = c[L.C_OCV_TAB]
        return max(0.0, v0 + soc * L.OCV_GRID * (c[L.C_OCV_TAB + 1] - v0))
    pos = min(1.0, soc) * L.OCV_GRID
    k = min(int(pos), L.OCV_GRID - 1)
    v0 = c[L.C_OCV_TAB + k]
    return v0 + (pos - k) * (c[L.C_OCV_TAB + k + 1] - v0)


@kernel(inline=True)
def soc_of(c, charge_C):
    """State of charge after ``charge_C`` coulombs drawn."""
    return c[L.C_SOC0] - charge_C * c[L.C_INV_CAP]


@kernel(inline=True)
def terminal_voltage(c, x, duty, w, wd):
    """Loaded pack voltage (V) and pack current (A) for ESC duties ``duty`` (4).

    Solves the pack/motor coupling in closed form (bldc: currents linear in V;
    tf2: power-balance quadratic).
    """
    return loaded_voltage(c, ocv_cell(c, soc_of(c, x[L.BQ])), x[L.BVRC], duty, w, wd)


@kernel(inline=True)
def loaded_voltage(c, v_ocv_cell, v_rc, duty, w, wd, lean=False):
    """:func:`terminal_voltage` given the open-circuit cell voltage ``v_ocv_cell`` (V) and
    the RC-branch voltage ``v_rc`` (V); ``lean``: the caller guarantees bldc motors.

    (The table lookup is the one data-dependent memory access of the physics step; the
    batch does it in a pass of its own so that the rest vectorises across vehicles.)
    """
    if c[L.C_BATT_MODEL] != 0.0:
        vb = c[L.C_CELLS] * c[L.C_NOMINAL]
        return vb, _pack_current(c, vb, duty, w, wd, lean)
    e = c[L.C_CELLS] * v_ocv_cell - v_rc
    r0 = c[L.C_R0]
    iav = c[L.C_AVIONICS]
    if lean or c[L.C_MOTOR_MODEL] == 0.0:
        s2 = duty[0] * duty[0] + duty[1] * duty[1] + duty[2] * duty[2] + duty[3] * duty[3]
        s1 = duty[0] * w[0] + duty[1] * w[1] + duty[2] * w[2] + duty[3] * w[3]
        g = c[L.C_INV_RM]
        vb = (e - r0 * (iav - c[L.C_KE] * s1 * g)) / (1.0 + r0 * s2 * g)
    else:
        p = _shaft_power(c, w, wd) * c[L.C_INV_EFF]
        # vb = e - r0 (p / vb + iav)  ->  vb^2 - (e - r0 iav) vb + r0 p = 0
        ee = e - r0 * iav
        disc = ee * ee - 4.0 * r0 * p
        vb = 0.5 * (ee + sqrt(disc)) if disc > 0.0 else 0.5 * ee
    vb = max(0.0, vb)
    return vb, _pack_current(c, vb, duty, w, wd, lean)


@kernel
def _shaft_power(c, w, wd):
    """tf2: the four rotors' shaft power ``Σ max(0, (d ω² + J_r ω̇) ω)``, W."""
    d, jr = c[L.C_D], c[L.C_JR]
    return (max(0.0, (d * w[0] * w[0] + jr * wd[0]) * w[0]) + max(0.0, (d * w[1] * w[1] + jr * wd[1]) * w[1])
            + max(0.0, (d * w[2] * w[2] + jr * wd[2]) * w[2]) + max(0.0, (d * w[3] * w[3] + jr * wd[3]) * w[3]))


@kernel
def _pack_current(c, vb, duty, w, wd, lean=False):
    if lean or c[L.C_MOTOR_MODEL] == 0.0:
        ke = c[L.C_KE]
        return c[L.C_AVIONICS] + c[L.C_INV_RM] * (
            duty[0] * (duty[0] * vb - ke * w[0]) + duty[1] * (duty[1] * vb - ke * w[1])
            + duty[2] * (duty[2] * vb - ke * w[2]) + duty[3] * (duty[3] * vb - ke * w[3]))
    return c[L.C_AVIONICS] + _shaft_power(c, w, wd) * c[L.C_INV_EFF] / max(vb, 0.1)


@kernel
def battery_update(c, x, current, dt):
    """Advance charge drawn and the RC branch by the physics step ``dt`` (the RC decay
    factor is precomputed for it) at constant ``current`` (A)."""
    x[L.BQ] += current * dt
    if c[L.C_R1] > 0.0:
        a = c[L.C_RC_DECAY]  # exp(-dt/tau1) for the physics step dt
        x[L.BVRC] = x[L.BVRC] * a + c[L.C_R1] * current * (1.0 - a)


def soc_at_cell_voltage(ocv_soc, ocv_cell_V, v_cell):
    """State of charge at which the open-circuit cell voltage equals ``v_cell`` (V)."""
    return float(np.interp(v_cell, np.asarray(ocv_cell_V), np.asarray(ocv_soc)))
