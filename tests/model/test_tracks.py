"""Recorded tracks as flights: a synthetic balloon flight whose winds and descent are known,
and the shared real radiosonde descents."""
import math
from pathlib import Path

import numpy as np
import pytest

from driftsheet import Inputs
from driftsheet.errors import InputError
from driftsheet.model.descent import air_density, mean_pass
from driftsheet.model.geo import to_east_north, to_latlon
from driftsheet.model.tracks import clean_track, recorded_flight
from driftsheet.units import FT, KNOT
from driftsheet.winds.tracks import read_track

REAL = Path(__file__).resolve().parents[2] / "samples" / "real-descents"   # copies of ../shared/real-descents
ATMOS = Inputs.from_dict(dict(f214_input=[[0, 0, 0, 0]], apogee_ft=1000, main_ft=0, mass_kg=1, body_diameter_in=1,
                              body_length_in=1, fin_area_sqin=0, drogue_diameter_in=0, drogue_cd=1, main_diameter_in=1,
                              main_cd=1, launch_alt_ft=0))


def wind_at(alt_m):
    """A westerly of 10 m/s at the ground growing 1 m/s per km (blowing toward the east)."""
    return 10.0 + alt_m / 1000.0


def synthetic_track(v0=5.0, rate_wobble=0.0, burst_m=10_000.0, ground_m=100.0, dt=2.0):
    """A balloon rising at 5 m/s from (50 N, 8 E) to the burst, then a parachute falling at
    v0 sqrt(rho0 / rho) to the ground, both carried east by the wind."""
    t, alt, east = [0.0], [ground_m], [0.0]
    while alt[-1] < burst_m:
        alt.append(alt[-1] + 5.0 * dt)
        east.append(east[-1] + wind_at(alt[-1]) * dt)
        t.append(t[-1] + dt)
    while alt[-1] > ground_m:
        rho = float(air_density(ATMOS, alt[-1] / FT))
        v = v0 * math.sqrt(ATMOS.density0 / rho) * (1 + rate_wobble * math.sin(t[-1] / 60.0))
        alt.append(max(ground_m, alt[-1] - v * dt))
        east.append(east[-1] + wind_at(alt[-1]) * dt)
        t.append(t[-1] + dt)
    lat, lon = to_latlon(50.0, 8.0, np.array(east), np.zeros(len(east)))
    return np.array(t) + 1.6e9, lat, lon, np.array(alt)


def test_a_balloon_flight_gives_its_own_winds_descent_and_landing():
    t, lat, lon, alt = synthetic_track()
    f = recorded_flight("S1", clean_track(t, lat, lon, alt), top_ft=24_000.0)
    # the ascent's winds: from the west, at the speed of the layer
    for alt_kft, heading, var, kt in f.f214:
        assert heading == pytest.approx(270.0, abs=0.5) and var == 0
        assert kt * KNOT == pytest.approx(wind_at(alt_kft * 1000 * FT), rel=0.01)
    # the fitted chute takes the observed descent time, and its mean pass lands where the track did
    d = {k: v for k, v in f.record.items() if not k.startswith("landed_") and k != "flight"}
    inp = Inputs.from_dict(dict(d, f214_input=f.f214))
    prof = mean_pass(inp)
    assert prof.descent_time_s == pytest.approx(f.descent_s, rel=1e-6)
    assert f.steadiness[2] / f.steadiness[0] < 1.02          # a steady descent, and measured so
    assert np.hypot(prof.landing_east_m, prof.landing_north_m) == pytest.approx(f.drift_m, rel=0.03)


def test_duplicates_are_merged_and_jumps_dropped():
    t, lat, lon, alt = synthetic_track()
    t = np.concatenate([t, t[:50]])           # a second receiver reporting the same seconds
    lat, lon, alt = (np.concatenate([x, x[:50]]) for x in (lat, lon, alt))
    alt = alt.copy()
    alt[1000] += 3000.0                        # one fix 3 km off
    tr = clean_track(t[::-1], lat[::-1], lon[::-1], alt[::-1])   # newest first, as radiosondy.info serves them
    assert tr.merged == 50 and tr.outliers == 1 and np.all(np.diff(tr.t_s) > 0)


def test_a_gap_or_an_unsteady_descent_is_refused_by_name():
    t, lat, lon, alt = synthetic_track()
    top = int(np.argmax(alt))
    keep = np.ones(t.size, bool)
    keep[top + 200:top + 300] = False          # 200 s without a fix on the way down
    with pytest.raises(InputError, match="a gap of 202 s in its descent"):
        recorded_flight("G", clean_track(t[keep], lat[keep], lon[keep], alt[keep]), top_ft=24_000.0)
    t, lat, lon, alt = synthetic_track(rate_wobble=0.4)
    with pytest.raises(InputError, match="not a steady parachute descent"):
        recorded_flight("U", clean_track(t, lat, lon, alt), top_ft=24_000.0)


def test_the_shared_radiosonde_descents():
    got = {}
    for p in sorted(REAL.glob("*.csv")):
        name, t, lat, lon, alt = read_track(p)
        try:
            got[name] = recorded_flight(name, clean_track(t, lat, lon, alt))
        except InputError as e:
            got[name] = e
    assert set(got) == {"R3330518", "R3320833", "T2940341"}
    # the README's third flight is not a steady parachute descent, and is said so
    assert isinstance(got["T2940341"], InputError) and "not a steady parachute descent" in got["T2940341"].problem
    for name, last in (("R3330518", (49.95600, 8.77716, 276)), ("R3320833", (49.84640, 8.70540, 342))):
        f = got[name]
        assert (f.record["landed_lat_deg"], f.record["landed_lon_deg"]) == pytest.approx(last[:2], abs=1e-5)
        assert f.record["launch_alt_ft"] == pytest.approx(last[2] / FT, abs=0.1)
        assert 23_000 < f.record["apogee_ft"] + f.record["launch_alt_ft"] <= 24_000
        assert 0.5 < f.record["forecast_age_h"] < 2.5          # the ascent was 1.5 to 2 hours earlier


def test_a_plain_csv_track_names_its_altitude_unit_and_reads_as_radiosondy_does(tmp_path):
    t, lat, lon, alt = synthetic_track()
    import datetime as dt
    rows = ["time,latitude,longitude,altitude_ft"] + [
        f"{dt.datetime.fromtimestamp(a, dt.timezone.utc).strftime('%Y-%m-%dT%H:%M:%SZ')},{b:.7f},{c:.7f},{d / FT:.2f}"
        for a, b, c, d in zip(t, lat, lon, alt)]
    p = tmp_path / "track.csv"
    p.write_text("\n".join(rows))
    name, t2, lat2, lon2, alt2 = read_track(p)
    assert name == "track" and np.allclose(t2, t) and np.allclose(alt2, alt, atol=0.01)
    f = recorded_flight(name, clean_track(t2, lat2, lon2, alt2))
    assert f.f214 and f.descent_s > 0
    # an altitude whose unit is not named is refused by name, never guessed
    p.write_text("time,latitude,longitude,altitude\n2021-04-28T07:10:44Z,49.9,8.7,276\n")
    from driftsheet.errors import ForecastProblem
    with pytest.raises(ForecastProblem, match="line 1: the altitude column is 'altitude', without a unit driftsheet "
                                              "reads; expected altitude_m"):
        read_track(p)
    p.write_text("time,latitude,longitude,elevation\n2021-04-28T07:10:44Z,49.9,8.7,276\n")
    with pytest.raises(ForecastProblem, match="line 1: the header has no altitude column; expected altitude_m"):
        read_track(p)
    p.write_text("time,latitude,longitude,altitude_m\n2021-04-28T07:10:44Z,49.9,8.7\n")
    with pytest.raises(ForecastProblem, match="line 2: has 3 field"):
        read_track(p)


EOSS = Path(__file__).resolve().parents[2].parent / "shared" / "real-descents" / "eoss-calibration"


def test_an_eosstracker_export_is_read_in_its_own_time_zone_never_as_utc():
    """The EOSS extracts (../shared/real-descents/eoss-calibration) start with two '#' lines
    and log packettime in Colorado's local time: read only with the zone, each time then the
    UTC instant it names (06:43:45 MDT on 13 July 2019 is 12:43:45Z)."""
    import datetime as dt
    from driftsheet.errors import ForecastProblem
    p = EOSS / "eoss-291.csv"
    with pytest.raises(ForecastProblem, match=r"eoss-291.csv: line 3: the times are eosstracker's packettime, local "
                                              r"time without an offset; expected the zone .*--time-zone"):
        read_track(p)
    name, t, lat, lon, alt = read_track(p, "America/Denver")
    assert name == "eoss-291"
    assert t[0] == dt.datetime(2019, 7, 13, 12, 43, 45, tzinfo=dt.timezone.utc).timestamp()
    assert (lat[0], lon[0], alt[0]) == (39.2794333333, -103.4946166667, 5905.0 * FT)
    assert np.array_equal(read_track(p, "-06:00")[1], t)    # MDT is UTC-6
    lines = [s for s in p.read_text().splitlines() if not s.startswith("#")]
    assert t.size == len(lines) - 1                          # every position row, none of the comments
    from driftsheet.winds.tracks import zone_of
    with pytest.raises(ValueError, match="not known here; expected an IANA name"):
        zone_of("Mars/Olympus")


# ---------------------------------------------------------------------- issue 37: tracks as loggers write them
import datetime as _dt  # noqa: E402

from helpers import cli  # noqa: E402
from recorded import SHARED, shared_tracks  # noqa: E402


def _plain_csv(path, t, lat, lon, alt_m):
    rows = ["time,latitude,longitude,altitude_m"] + [
        f"{_dt.datetime.fromtimestamp(a, _dt.timezone.utc).isoformat(timespec='milliseconds')},{b:.7f},{c:.7f},{d:.2f}"
        for a, b, c, d in zip(t, lat, lon, alt_m)]
    path.write_text("\n".join(rows) + "\n")
    return path


def logger_style(path, name="R3330518.csv", pad_s=1200.0, rest_s=3600.0, seed=3):
    """A real radiosonde track as an on-board logger writes it: 20 minutes on the pad before
    the launch, four fixes a second (timestamps jittering within it, a metre of scatter), and
    an hour at rest where the track ended."""
    _, t, lat, lon, alt = read_track(SHARED / name)
    tr = clean_track(t, lat, lon, alt)
    rng = np.random.default_rng(seed)
    pad_alt = 376.0                                   # Idar-Oberstein, the README's launch site
    climb_s = (tr.alt_m[0] - pad_alt) / 5.0           # the climb below the first fix, at 5 m/s
    pad_t = tr.t_s[0] - climb_s - np.arange(pad_s, -1, -1.0)
    rest_t = tr.t_s[-1] + 1.0 + np.arange(0, rest_s, 1.0)
    parts = []
    for tt, la, lo, al in ((pad_t, tr.lat[0], tr.lon[0], pad_alt), (rest_t, tr.lat[-1], tr.lon[-1], tr.alt_m[-1])):
        n = tt.size
        parts.append((tt, la + rng.normal(0, 1e-5, n), lo + rng.normal(0, 1.5e-5, n), al + rng.normal(0, 1.5, n)))
    quads = []
    for k in range(4):   # each fix reported four times within its second, the first on the second
        jitter = 0.0 if k == 0 else 0.1 * k + rng.uniform(0.0, 0.08, tr.t_s.size)
        quads.append((tr.t_s + jitter, tr.lat + rng.normal(0, 5e-6, tr.t_s.size),
                      tr.lon + rng.normal(0, 7e-6, tr.t_s.size), tr.alt_m + rng.normal(0, 0.5, tr.t_s.size)))
    t, la, lo, al = (np.concatenate([p[i] for p in [parts[0], *quads, parts[1]]]) for i in range(4))
    order = np.argsort(t, kind="stable")
    return _plain_csv(path, t[order], la[order], lo[order], al[order]), tr


def test_a_logger_track_lands_where_it_comes_to_rest_not_at_its_last_fix(tmp_path, capsys):
    """Failing first: the hour on the ground was part of the 'descent' (refused as unsteady)."""
    from driftsheet.commands.flight import read_tracks
    logger, tr = logger_style(tmp_path / "logger.csv")
    plain = _plain_csv(tmp_path / "plain.csv", tr.t_s, tr.lat, tr.lon, tr.alt_m)
    got = read_tracks([logger, plain])
    assert not got.refused, got.refused
    f, ref = got.flights
    assert f.descent_s == pytest.approx(ref.descent_s, abs=1.5)            # the hour at rest is not descent
    assert (f.record["landed_lat_deg"], f.record["landed_lon_deg"]) == pytest.approx(
        (ref.record["landed_lat_deg"], ref.record["landed_lon_deg"]), abs=1e-4)    # within ~10 m of the last fix
    assert f.record["launch_alt_ft"] == pytest.approx(ref.record["launch_alt_ft"], abs=5 / FT)
    assert len(f.f214) == len(ref.f214)                                     # the pad's fixes make no wind
    for a, b in zip(f.f214, ref.f214):
        assert a[0] == pytest.approx(b[0], abs=0.01) and a[3] == pytest.approx(b[3], abs=0.3)
    climb_h = (tr.alt_m[0] - 376.0) / 5.0 / 3600
    assert f.record["forecast_age_h"] == pytest.approx(ref.record["forecast_age_h"] + climb_h, abs=0.002)
    rc, out, _ = cli("flight", logger, "-o", tmp_path / "f.xlsx", capsys=capsys)
    assert rc == 0
    assert "the 3,600 fixes after it (60 min at rest) are dropped" in out
    assert "the 1,200 fixes before the launch" in out and "(20 min on the pad) are dropped" in out
    assert f"{3 * tr.t_s.size:,} fixes reported within a second of another merged" in out


def test_the_touchdown_in_the_last_leg_is_where_the_last_fall_meets_the_ground():
    """A sparse tracker: the last fix falling 60 m up, the next on the ground 40 s later."""
    t, lat, lon, alt = synthetic_track(ground_m=100.0, dt=1.0)
    down = t.size - 1                                       # the track ends on touching the ground
    last = int(np.flatnonzero(alt >= 160.0)[-1])            # falling, 60 m above the ground
    t, lat, lon, alt = (np.r_[x, [x[-1]] * 2] for x in (t, lat, lon, alt))
    t[-2:] = t[down] + np.array([40.0, 100.0])              # then at rest, heard 40 s and 100 s later
    keep = np.unique(np.r_[np.arange(0, last + 1, 10), last, down + 1, down + 2])
    f = recorded_flight("S", clean_track(t[keep], lat[keep], lon[keep], alt[keep]), top_ft=24_000.0)
    start = f.top_time_s
    assert start + f.descent_s == pytest.approx(t[down], abs=2.0)   # not the first fix at rest, 40 s later
    assert any("the touchdown is taken at" in n for n in f.notes)


def test_an_ascent_short_of_the_top_starts_the_descent_where_both_reach():
    """Failing first: a burst at 5,000 m under --top-ft 24,000 was refused."""
    t, lat, lon, alt = synthetic_track(burst_m=5_000.0)
    f = recorded_flight("B", clean_track(t, lat, lon, alt), top_ft=24_000.0)
    top_ft = f.record["apogee_ft"] + f.record["launch_alt_ft"]
    assert 4_950 / FT < top_ft <= 5_000 / FT
    assert any("under the 7,315 m (24,000 ft) of --top-ft: the descent starts at the highest level" in n
               for n in f.notes)


def test_a_sparse_ascent_gives_deeper_layers_not_no_winds():
    """Failing first: a fix a minute (300 m of climb) left every 1,000 ft layer under three
    fixes, and the flight was refused for 'no ascent winds'."""
    t, lat, lon, alt = synthetic_track()
    top = int(np.argmax(alt))
    keep = np.r_[np.arange(0, top, 30), np.arange(top, t.size)]
    f = recorded_flight("P", clean_track(t[keep], lat[keep], lon[keep], alt[keep]), top_ft=24_000.0)
    assert len(f.f214) >= 8
    for alt_kft, heading, _, kt in f.f214:
        assert heading == pytest.approx(270.0, abs=0.5)
        assert kt * KNOT == pytest.approx(wind_at(alt_kft * 1000 * FT), rel=0.05)


@pytest.fixture(scope="module")
def shared_read(tmp_path_factory):
    from driftsheet.commands.flight import read_tracks
    return read_tracks(shared_tracks(tmp_path_factory.mktemp("tracks")))


def docs_flights() -> dict:
    """The docs' table of the shared recorded flights: flight -> (outcome, descent, note)."""
    from helpers import ROOT
    text = (ROOT / "docs" / "MODEL.md").read_text()
    section = text.split("### The shared recorded flights")[1].split("\n## ")[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[1] in ("kept", "left out", "no track"):
            rows[cells[0]] = tuple(cells[1:])
    return rows


def test_every_shared_recorded_flight_is_kept_or_left_out_as_the_docs_say(shared_read):
    docs = docs_flights()
    kept = {f.name: f for f in shared_read.flights}
    refused = {Path(n).stem: why for n, why in shared_read.refused}
    assert set(kept) | set(refused) == {n for n, row in docs.items() if row[0] != "no track"}
    assert len(kept) == 51 and len(docs) == 3 + 50 + 9
    for name, (outcome, descent, note) in docs.items():
        if outcome == "kept":
            f = kept[name]
            assert descent == f"{f.descent_s:,.0f} s from {f.record['apogee_ft'] + f.record['launch_alt_ft']:,.0f} ft"
            assert ("comes to rest" in note) == any(n.startswith("the track comes to rest") for n in f.notes)
            held = [b.split("held below ")[1] for b in note.split("; ") if b.startswith("lowest wind held below")]
            assert held == [n.split("start at ")[1].split(" AMSL")[0] for n in f.notes
                            if n.startswith("the ascent's winds start")], name
        elif outcome == "left out":
            assert refused[name].split("; expected")[0] == note, name
        else:
            assert not (SHARED / "eoss-calibration" / f"{name}.csv").exists()


def test_a_real_tracker_landing_on_the_ground_after_its_last_fall(shared_read):
    """EOSS-291 (its README): the last fix falling 5,470 ft at 08:50:30 MDT, then 5,299 and
    5,303 ft at 08:51:15 and 08:51:30, 0 mph, on the ground."""
    f = next(f for f in shared_read.flights if f.name == "eoss-291")
    mdt = _dt.timezone(_dt.timedelta(hours=-6))
    end = f.top_time_s + f.descent_s
    assert _dt.datetime(2019, 7, 13, 8, 50, 30, tzinfo=mdt).timestamp() < end
    assert end < _dt.datetime(2019, 7, 13, 8, 51, 15, tzinfo=mdt).timestamp()
    assert f.record["launch_alt_ft"] == pytest.approx(5299.0, abs=0.01)       # the first fix at rest
    assert (f.record["landed_lat_deg"], f.record["landed_lon_deg"]) == (39.2384, -103.6419666667)


def test_a_logger_at_rest_with_metres_of_gps_jitter_then_carried_away_lands_where_it_came_to_rest():
    """Failing first: a logger's fixes at rest scatter by metres from fix to fix (here 3 m
    across and 4 m up or down, white), and after its half hour on the ground it is carried
    away at a walk; the rest was never found (one fix 15 m off its neighbours broke it, and
    the track did not end at rest), so the hour on the pad and the ground were 'descent',
    refused as unsteady. The touchdown is the first rest after the top, in the fixes' own
    scatter; the pad's rest is found the same way."""
    _, t, lat, lon, alt = read_track(SHARED / "R3330518.csv")
    tr = clean_track(t, lat, lon, alt)
    rng = np.random.default_rng(7)
    pad_alt, m_deg = 376.0, 1 / 111_320.0
    cos = math.cos(math.radians(tr.lat[-1]))
    pad_t = tr.t_s[0] - (tr.alt_m[0] - pad_alt) / 5.0 - np.arange(900.0, 0.0, -1.0)    # 15 min on the pad
    rest_t = tr.t_s[-1] + 1.0 + np.arange(0.0, 1800.0, 1.0)                              # half an hour on the ground
    walk_t = rest_t[-1] + 1.0 + np.arange(0.0, 600.0, 1.0)                               # then ten minutes' walk north
    def jittered(tt, la, lo, al):
        n = tt.size
        return (tt, la + rng.normal(0, 3.0, n) * m_deg, lo + rng.normal(0, 3.0, n) * m_deg / cos,
                al + rng.normal(0, 4.0, n))
    parts = [jittered(pad_t, tr.lat[0], tr.lon[0], pad_alt), (tr.t_s, tr.lat, tr.lon, tr.alt_m),
             jittered(rest_t, tr.lat[-1], tr.lon[-1], tr.alt_m[-1]),
             jittered(walk_t, tr.lat[-1] + 1.4 * (walk_t - walk_t[0]) * m_deg, np.full(walk_t.size, tr.lon[-1]),
                      np.full(walk_t.size, tr.alt_m[-1]))]
    logger = clean_track(*(np.concatenate([p[i] for p in parts]) for i in range(4)))
    ref, f = recorded_flight("R", tr), recorded_flight("L", logger)
    assert f.descent_s == pytest.approx(ref.descent_s, abs=2.0)
    assert f.top_time_s == ref.top_time_s
    assert f.record["launch_alt_ft"] == pytest.approx(ref.record["launch_alt_ft"], abs=5.0 / FT)   # the median at rest
    east, north = (float(x[0]) for x in to_east_north(ref.record["landed_lat_deg"], ref.record["landed_lon_deg"],
                                                       np.array([f.record["landed_lat_deg"]]),
                                                       np.array([f.record["landed_lon_deg"]])))
    assert math.hypot(east, north) < 5.0                        # the rest's own place, not a fix of its scatter
    assert len(f.f214) == len(ref.f214)
    assert any(n.startswith("the track starts at rest: the 899 fixes before the launch") for n in f.notes), f.notes
    after = next(n for n in f.notes if n.startswith("the track comes to rest"))
    assert "the 2,400 fixes after it (40 min: at rest, then moving) are dropped" in after, after


def test_a_tracker_repeating_a_stale_fix_in_the_air_has_not_landed():
    """A minute and a half of one fix repeated 3 km up (a tracker that lost its lock) is not
    the first rest after the top, since the track falls on from it far below: the flight is
    not read as landing 3 km up (it is refused, its descent not steady, as it is not)."""
    t, lat, lon, alt = synthetic_track(ground_m=100.0, dt=2.0)
    i = int(np.flatnonzero((t > t[np.argmax(alt)]) & (alt < 3_000.0))[0])
    stale = slice(i, i + 45)
    lat[stale], lon[stale], alt[stale] = lat[i], lon[i], alt[i]
    with pytest.raises(InputError, match="not a steady parachute descent"):
        recorded_flight("S", clean_track(t, lat, lon, alt), top_ft=24_000.0)


def test_a_last_fix_on_the_ground_after_a_gap_is_the_rest_it_came_to(shared_read):
    """EOSS-312 (its README): the last fix falling 5,580 ft at 09:04:15 MDT, about 5 m/s, then
    one fix 7.5 minutes later at 5,392 ft, 0 mph, on the ground. Failing first: left out for
    the gap. The touchdown is where the last minute's fall meets that ground."""
    f = next(f for f in shared_read.flights if f.name == "eoss-312")
    mdt = _dt.timezone(_dt.timedelta(hours=-6))
    last_falling = _dt.datetime(2021, 8, 1, 9, 4, 15, tzinfo=mdt).timestamp()
    rate = (6082.0 - 5580.0) * FT / 30.0                     # its last 30 s: 09:03:45 to 09:04:15
    assert f.top_time_s + f.descent_s == pytest.approx(last_falling + (5580.0 - 5392.0) * FT / rate, abs=1.0)
    assert f.record["launch_alt_ft"] == pytest.approx(5392.0, abs=0.01)
    assert (f.record["landed_lat_deg"], f.record["landed_lon_deg"]) == (38.9778333333, -103.6733333333)
    assert any("only 57 m below it" in n and "it is on the ground" in n for n in f.notes)
