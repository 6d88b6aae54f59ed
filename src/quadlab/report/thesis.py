"""``quadlab report thesis``: the thesis's tables and figures regenerated, side by side
with quadlab's corrected values and the ERRATA reason wherever they differ.

Writes ``report.md`` and its PNG figures into one folder:
Table III-1 (thesis printed / thesis preset / quadlab f450 / why), the component
inertia recomputation (III.2.2), the hover operating point and its figures (III.2.3–
III.2.4, II.3.6), the battery under a long hover, and Figures III-13 and III-14.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from quadlab.dynamics.coefficients import derive
from quadlab.errors import QuadlabError
from quadlab.params.loader import load_airframe
from quadlab.sim.closed_loop import hover_summary, simulate
from quadlab.sim.metrics import metrics_table, run_step_metrics
from quadlab.sim.scenario import load_scenario

__all__ = ["build_report", "table_iii_1"]

#: Table III-1 exactly as printed in the thesis.
TABLE_III_1 = {
    "Ixx": (5e-3, "kg·m²"),
    "Iyy": (5e-3, "kg·m²"),
    "Izz": (19.8e-3, "kg·m²"),
    "b": (2.52e-6, "N·s²"),
    "d": (9.17e-7, "N·m·s²"),
    "J_r": (3.0009e-5, "kg·m²"),
    "m": (0.950, "kg"),
}

_WHY = {
    "Ixx": "3.10 adds 4×I_M1x as if all four motors sat on the x-axis, and 3.2's I_cx is mis-computed; "
           "recomputed with the motors on the X diagonals (ERRATA 3.2, 3.10)",
    "Iyy": "3.10 sets Iyy = Ixx without computing it; 3.3's I_Ey is wrong (ERRATA 3.3, 3.10)",
    "Izz": "motors, gears, propellers at l = 0.225 m (F450) instead of 0.21 m",
    "b": "",
    "d": "d/b = tan α is dimensionally wrong and ~27× too large; from APC 8x4.5 C_P/C_T (ERRATA 3.14)",
    "J_r": "no derivation in the thesis; bell (thin ring) + propeller (M R²/3)",
    "m": "",
}


def table_iii_1(thesis, f450) -> list[tuple[str, float, float, float, str, str]]:
    """Rows ``(symbol, printed, thesis preset, f450, unit, why)`` of Table III-1."""
    vals = {
        "Ixx": lambda a: a.body.inertia_kgm2[0],
        "Iyy": lambda a: a.body.inertia_kgm2[1],
        "Izz": lambda a: a.body.inertia_kgm2[2],
        "b": lambda a: a.rotors.thrust_coeff_N_s2,
        "d": lambda a: a.rotors.torque_coeff_Nm_s2,
        "J_r": lambda a: a.rotors.inertia_kgm2,
        "m": lambda a: a.body.mass_kg,
    }
    rows = []
    for k, (printed, unit) in TABLE_III_1.items():
        t, f = vals[k](thesis), vals[k](f450)
        why = _WHY[k] if not math.isclose(t, f, rel_tol=1e-9) else "same"
        rows.append((k, printed, t, f, unit, why))
    return rows


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _md_table(head, rows) -> str:
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _hover_figure(thesis, f450, path: Path) -> Path:
    """Thrust and shaft power per rotor vs speed for both presets, hover points marked."""
    plt = _plt()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    w = np.linspace(0, 1500, 301)
    for af, style in ((thesis, "--"), (f450, "-")):
        b, d = af.rotors.thrust_coeff_N_s2, af.rotors.torque_coeff_Nm_s2
        wh = af.hover_rotor_speed()
        a1.plot(w, b * w**2, style, label=f"{af.name}: F = b ω²")
        a2.semilogy(w[1:], d * w[1:] ** 3, style, label=f"{af.name}: P = d ω³")
        a2.plot([wh], [d * wh**3], "o")
    a1.axhline(0.95 * 9.80665 / 4, color="gray", lw=0.8)
    a1.plot([thesis.hover_rotor_speed()], [0.95 * 9.80665 / 4], "ko", label="hover, 0.95 kg (961 rad/s)")
    a1.plot([823.603], [0.7 * 9.8 / 4], "k^", label="thesis 3.13: 0.7 kg at 823.6 rad/s")
    a2.axhline(150.0, color="tab:red", lw=0.8, label="A2212 max power 150 W (Table I-1)")
    a1.set_xlabel("rotor speed [rad/s]")
    a1.set_ylabel("thrust per rotor [N]")
    a2.set_xlabel("rotor speed [rad/s]")
    a2.set_ylabel("shaft power per rotor [W]")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    fig.suptitle("Hover operating point (III.2.3–III.2.4): same b, the thesis's d needs 815 W per motor")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _motor_figure(thesis, f450, path: Path) -> Path:
    """Rotor speed response to a voltage step: 2.61 (thesis) vs the loaded bldc (f450)."""
    from quadlab.dynamics.motor import motor_advance, voltage_for_speed

    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    dt = 1e-4
    for af, style in ((thesis, "--"), (f450, "-")):
        c = derive(af, dt)
        w0 = 800.0
        v1 = voltage_for_speed(c, 1000.0)
        w = (w0,) * 4
        wd = (0.0,) * 4
        v = (v1,) * 4
        out = [w0]
        for _ in range(1000):
            _, _, _, w, wd = motor_advance(c, w, wd, v)
            out.append(w[0])
        ax.plot(np.arange(len(out)) * dt * 1e3, out, style, label=f"{af.name} ({af.motor.model})")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("rotor speed [rad/s]")
    ax.set_title("Motor step 800 → 1000 rad/s: 2.61 (τm = 1.7 ms) vs rotor + propeller + load (≈ 22 ms)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def build_report(out_dir: str | Path = "quadlab-out/report") -> Path:
    """Regenerate the thesis report into ``out_dir``; returns the path of ``report.md``."""
    from quadlab.ident import inertia_from_components, load_components, thesis_drag, thesis_hover
    from quadlab.ident.inertia import format_inertia_report
    from quadlab.sim.plots import plot_all

    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise QuadlabError(f"cannot create {out}: {exc.strerror}") from None
    thesis, f450 = load_airframe("thesis"), load_airframe("f450")
    md = ["# The thesis reproduced by quadlab", "",
          "Regenerated by `quadlab report thesis`.  *Thesis* is the value printed in the thesis; "
          "*thesis preset* is what quadlab's `thesis` airframe uses (identical by design); *quadlab "
          "(f450)* is the default airframe with the corrected physics; *why* gives the ERRATA reason. "
          "Every deviation, by equation number: `docs/deviations.md`.  Frames: quadlab is NED/FRD, "
          "so a thesis pitch or yaw of +x is −x here.", ""]

    md += ["## Table III-1: parameters obtained by identification", ""]
    rows = [(k, _fmt(p), _fmt(t), _fmt(f), u, why) for k, p, t, f, u, why in table_iii_1(thesis, f450)]
    md += [_md_table(["parameter", "thesis", "thesis preset", "quadlab (f450)", "unit", "why"], rows), ""]

    md += ["## Inertia from components (III.2.2, 3.2–3.10)", "",
           "The thesis's own component table (`quadlab identify inertia --components thesis`):", "",
           "```", format_inertia_report(inertia_from_components(load_components("thesis"), layout="x")), "```",
           "", "The F450 preset's inertia (`--components f450`, motors at l = 0.225 m):", "",
           "```", format_inertia_report(inertia_from_components(load_components("f450"), layout="x")), "```", ""]

    th, dr = thesis_hover(), thesis_drag()
    md += ["## Lift and drag coefficients (3.11–3.15)", ""]
    md += [f"- {n}" for n in th.notes + dr.notes]
    md += [""]
    hov = [("thesis", hover_summary(thesis)), ("f450", hover_summary(f450))]
    md += ["## Hover operating point", ""]
    keys = [("rotor_speed_rad_s", "rotor speed [rad/s]"), ("rotor_speed_rpm", "rotor speed [rpm]"),
            ("thrust_per_motor_N", "thrust per motor [N]"), ("torque_per_motor_Nm", "drag torque per motor [N·m]"),
            ("shaft_power_per_motor_W", "shaft power per motor [W]"), ("motor_voltage_V", "motor voltage [V]"),
            ("motor_current_A", "motor current [A]"), ("max_rotor_speed_rad_s", "max rotor speed, full pack [rad/s]")]
    md += [_md_table(["quantity", "thesis preset", "quadlab (f450)"],
                     [(label, _fmt(hov[0][1][k]), _fmt(hov[1][1][k])) for k, label in keys]), ""]
    _hover_figure(thesis, f450, out / "hover.png")
    _motor_figure(thesis, f450, out / "motor_step.png")
    md += ["![hover](hover.png)", "", "![motor step](motor_step.png)", ""]

    md += ["## Simulation (III.5)", ""]
    for name, caption in (("fig_III_13", "Figure III-13: attitude tracking, Kp=3, kd=0.8, ki=0.08 (roll, pitch), "
                                          "Kp=2.8, kd=0.4, ki=0.03 (yaw)"),
                          ("fig_III_14_rad", "Figure III-14 as printed: roll = pitch = yaw = 1 (rad)"),
                          ("fig_III_14_deg", "Figure III-14 in degrees: roll = pitch = yaw = 1°")):
        sc = load_scenario(name)
        res = simulate(thesis, sc)
        plot_all(res, out, stem=name, cells=thesis.battery.cells, cutoff=thesis.battery.cutoff_cell_V)
        md += [f"### {caption}", "", sc.description, "", "```", metrics_table(run_step_metrics(res, sc)), "```", ""]
        z, x = res["pos_n_z"][-1], math.hypot(res["pos_n_x"][-1], res["pos_n_y"][-1])
        md += [f"After {sc.duration_s:g} s: {z:+.2f} m in z (NED, + is down), {x:.2f} m horizontally; "
               f"mean pack current {res.info['mean_current_A']:.0f} A (the thesis's d).", "",
               f"![{name}]({name}_attitude.png)", ""]
        if name == "fig_III_14_rad":
            md += ["As printed, '1' is 1 rad = 57.3° on every axis at once.  The attitude loop reaches it, "
                   "but with thrust held at m·g the vertical component is m·g·cos²(1 rad) = 0.29·m·g: the "
                   "quadrotor falls and slides away — the small-angle model (3.25) behind the design does not "
                   "hold there.", ""]

    sc = load_scenario("hover_endurance")
    res = simulate(f450, sc, progress=False)
    plot_all(res, out, stem="hover_endurance", cells=f450.battery.cells, cutoff=f450.battery.cutoff_cell_V)
    info = res.info
    md += ["## Battery: the F450 hovering until the floor (I.5.6)", "",
           f"Mean pack current {info['mean_current_A']:.1f} A; estimated flight time "
           f"{info['flight_time_s'] / 60:.1f} min; the loaded voltage reaches "
           f"{f450.battery.cutoff_cell_V} V/cell at "
           + (f"{info['cutoff_reached_s'] / 60:.1f} min." if info.get("cutoff_reached_s") else "— (not reached)."),
           "", "![battery](hover_endurance_battery.png)", ""]
    path = out / "report.md"
    path.write_text("\n".join(md) + "\n", encoding="utf-8")
    return path
