"""What the ascent reads from an OpenRocket data branch (docs/MODEL.md "The ascent's data"), on the
real shared designs: the drag OpenRocket flew, the thrust between sparse rows, the body's normal
force and moment of inertia."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from driftsheet.model.ascent import Atmosphere, Rod, fly
from driftsheet.model.ascent_check import ISA, recorded_wind
from driftsheet.model.databranch import ascent_data, coarse_thrust, drag_tables, pitch_of

DESIGNS = Path(__file__).resolve().parents[2].parent / "shared" / "designs"


def source(name: str):
    from driftsheet.commands.ascent import design_sources
    return design_sources(DESIGNS / name, first=True)[0]


def test_the_drag_is_the_drag_openrocket_flew_not_its_drag_coefficient_column():
    """ARC_payload_rocket's recorded coast follows its Drag force column (the vertical
    acceleration is -D/m vz/v - g), and that drag is 1.25 times 1/2 rho v² Cd A of its Drag
    coefficient column: the ascent's Cd(Mach) gives the Drag force, row by row."""
    t = source("openrocket--ARC_payload_rocket.ork").table
    coast = (t.thrust_n <= 0) & (t.speed_ms > 20) & (t.time_s < t.time_s[-1])
    dvz = np.gradient(t.vz_ms, t.time_s)
    with np.errstate(divide="ignore", invalid="ignore"):
        flown = -(dvz + ISA["gravity"]) * t.mass_kg * t.speed_ms / t.vz_ms    # the drag the motion shows
    q_a = 0.5 * t.density_kgm3 * (t.mach * t.sound_ms) ** 2 * t.area_m2
    assert np.median(flown[coast] / t.drag_n[coast]) == pytest.approx(1.0, abs=0.01)
    assert np.median(t.drag_n[coast] / (q_a * t.cd)[coast]) == pytest.approx(1.25, abs=0.02)
    table = drag_tables(t)[0]
    ours = q_a * table.cd_at(t.mach) * table.area_m2 / t.area_m2
    assert np.median(np.abs(ours[coast] / t.drag_n[coast] - 1)) < 0.01


def test_sparse_rows_fly_the_impulse_the_rows_show():
    """OpenRocket 12.03's asimple.ork holds a row every 0.25 s: four rows over its 0.74 s burn.
    The thrust fitted to the impulse the rows' velocities show flies the rocket through
    OpenRocket's recorded heights (2.29 N s from lift-off); a straight line between the rows'
    thrusts (2.08 N s) falls short of them by more than 10 %."""
    src = source("openrocket--asimple.ork")
    t = src.table
    data = ascent_data(t, src.conditions.length_m)
    _times, _thrust, refined = coarse_thrust(t)
    assert refined == 3
    linear = dataclasses.replace(data, time_s=t.time_s, thrust_n=t.thrust_n, mass_kg=t.mass_kg)
    from driftsheet.commands.import_design import design_root
    from driftsheet.model.databranch import branch_rows
    sim = [s for s in design_root(DESIGNS / "openrocket--asimple.ork").iter("simulation")
           if s.findtext("name") == "Simulation 1"][0]
    types, rows, _ev = branch_rows(sim)
    rows = rows[(rows[:, types.index("Time")] > 0) & (rows[:, types.index("Time")] <= 3.0)]
    burnt, heights = rows[:, types.index("Time")], rows[:, types.index("Altitude")]     # OpenRocket's own
    atm = Atmosphere(site_m=0.0, **ISA)
    got = {}
    for key, d in (("fitted", data), ("linear", linear)):
        track = fly(d, Rod(1.0), atm, recorded_wind(src) or (lambda z, _t: (0 * z, 0 * z)), keep_track=True).track
        got[key] = np.interp(burnt, track["t"], track["z"])
    np.testing.assert_allclose(got["fitted"], heights, rtol=0.01, atol=0.15)
    assert np.max(np.abs(got["linear"] / heights - 1)) > 0.10
    impulse = lambda x, y: float(np.sum(np.diff(x) * 0.5 * (y[1:] + y[:-1])))
    assert impulse(t.time_s, t.thrust_n) == pytest.approx(2.08, abs=0.01)
    assert impulse(data.time_s, data.thrust_n) == pytest.approx(2.29, abs=0.02)


def test_the_normal_force_fit_gives_openrocket_s_normal_force_and_its_centre():
    """CN = CNa(M) sin a + CNb sin² a, and its moment about the nose, fitted to the rows at
    angles up to 15°: it gives the Normal force coefficient of every row within 3 % and the CP
    within 5 mm, the centre moving forward at large angles (OpenRocket's body lift) as the
    rows' does."""
    t = source("openrocket--A_simple_model_rocket.ork").table
    pitch, _why = pitch_of(t, 0.4)
    p = pitch.tables[0]
    a = np.abs(t.aoa_rad)
    use = np.isfinite(t.cn) & np.isfinite(t.cp_m) & (a > 0.003) & (a < np.radians(15))
    cna = np.interp(t.mach[use], p.mach, p.cn_alpha)
    s = np.sin(a[use])
    cn = cna * s + p.body_cn * s ** 2
    cp = (cna * s * np.interp(t.mach[use], p.mach, p.cp_m) + p.body_cn * s ** 2 * p.body_cp_m) / cn
    assert np.sqrt(np.mean((cn / t.cn[use] - 1) ** 2)) < 0.03
    assert np.max(np.abs(cp - t.cp_m[use])) < 0.005
    wide = a[use] > np.radians(5)
    assert wide.sum() >= 3 and np.all(t.cp_m[use][wide] < p.cp_m.max() - 0.005)   # the rows' CP forward, as ours
    assert p.body_cp_m < p.cp_m.min()          # the body's lift acts ahead of the fins'


def test_a_branch_without_a_moment_of_inertia_takes_a_uniform_body_of_the_rocket_s_length():
    src = source("openrocket-1.0.0--A_simple_model_rocket.ork")
    assert src.table.column("inertia_kgm2") is None and src.conditions.length_m == pytest.approx(0.4)
    pitch, _ = pitch_of(src.table, src.conditions.length_m)
    assert "uniform body of its length 0.400 m" in pitch.source
    np.testing.assert_allclose(np.interp(src.table.time_s, pitch.time_s, pitch.inertia_kgm2),
                               src.table.mass_kg * 0.4 ** 2 / 12)
    assert pitch_of(src.table, None) == (None, "the data branch gives no moment of inertia, and no length of the "
                                               "rocket is known")
