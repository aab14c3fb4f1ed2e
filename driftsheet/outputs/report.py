"""The facts of the one-page RSO report, in the order they are shown: one declaration for the
PDF page (:mod:`driftsheet.outputs.rso_page`, drawn with matplotlib) and the workbook's
Report sheet (:mod:`driftsheet.workbook.report_sheet`, cells and a native chart), so that the
two cannot drift apart. Nothing here draws: it is words and numbers.

Every distance is from the pad (the RSO's frame), in m; P(outside) is a share with its 95 %
interval; energies in J.
"""
from __future__ import annotations

import textwrap
from dataclasses import dataclass, field

from .. import __version__
from ..model.decision import UNCHECKED_GO_HEAD, VERDICT_WORDS, WIND_NO_GO_HEAD
from ..model.failures import SPEC_OF
from ..model.rso import TAIL
from ..model.wording import latlon_words, pct_band, pct_band_short, pct_interval

#: The report's headline, by verdict, where the model sets it.
HEADLINES = {"go": "GO is supported by the model", "no-go": "NO-GO advised by the model",
             "undecided": "Undecided: the model cannot separate P(outside) from the threshold",
             None: "No range boundary given"}


def headline(result) -> tuple[str | None, str]:
    """The banner's colour (a verdict's) and words: the model's verdict, or the safety code's
    surface-wind limit where it sets a NO-GO, and never green where that limit could not be
    checked (no surface wind known)."""
    verdict, limit = result.verdict, result.inputs.surface_wind_limit_mph
    if result.wind_over_limit:
        return "no-go", WIND_NO_GO_HEAD
    if verdict == "go" and not result.surface.known:
        return "undecided", UNCHECKED_GO_HEAD
    if verdict is None and not result.surface.known:
        return None, f"{HEADLINES[None]}; the {limit:g} mph surface-wind limit could not be checked"
    return verdict, HEADLINES[verdict]
#: What the advice is and what the model leaves out, said once at the foot of a page (the
#: advice's own closing words, TAIL, are these: a page that prints them here drops them there).
DISCLAIMER = (TAIL + " The paper's model is experimental and uncalibrated (the paper's words). The descent starts "
              "at apogee and moves with the forecast wind; a failure mode flies without the failed chutes.")


@dataclass(frozen=True)
class Fact:
    """One labelled fact, in words and numbers as the page prints it and the sheet holds it."""

    label: str
    text: str


@dataclass(frozen=True)
class FactTable:
    """A small table: its title, header and rows of text, and the share of the width each
    column takes on the Report sheet (the page measures its columns from their text)."""

    title: str
    header: list[str]
    rows: list[list[str]]
    widths: list[float]


@dataclass(frozen=True)
class Report:
    """The one-page report's content, top to bottom."""

    title: str
    book: str
    lines: list[str]                 # the run, in words
    verdict: str | None              # the banner's colour: a verdict's (never green where the wind is unchecked)
    headline: str
    advice: str
    inputs: list[Fact]
    results: list[Fact]
    results_title: str               # "Results (around the pad)", and whose landings with failure modes set
    modes: FactTable
    models: FactTable
    same_note: str | None
    warnings: list[str] = field(default_factory=list)
    footer: list[str] = field(default_factory=list)

    results_note: str = ""           # which distance is from the pad, and what the others are
    run_line: str = ""               # the seed, the run's time and the version (the footer has the model too)

    @property
    def advice_said(self) -> str:
        """The advice as a page prints it: without its closing words on what advice is, which
        the page's footer says once (:data:`DISCLAIMER`)."""
        return self.advice.replace(TAIL, "").strip()

    def advice_lines(self, width: int = 118) -> list[str]:
        return textwrap.wrap(self.advice_said, width)


def mode_table(result) -> FactTable:
    """Every distinct descent: its chance, its mean pass from the pad, P(outside)."""
    rows = []
    for o in result.modes:
        po = o.outside
        risk = pct_band_short(po.p, po.ci_low, po.ci_high, result.p_places) if po else ("not flown" if not o.flown else "—")
        rows.append([o.mode.label + (" +" if o.mode.same_as else ""), o.mode.chance_short,
                     f"{o.pad_range_m:,.0f} m at {o.pad_bearing_deg:.0f}°", f"{o.touchdown.descent_time_s:,.0f} s",
                     f"{o.touchdown.landing_speed_ms:.1f} m/s", f"{o.energy.mean_pass_j:,.0f} J", risk])
    if result.combined:
        c = result.combined
        rows.append(["All descents, weighted", "100 %", "", "", "", "", pct_band_short(c.p, c.ci_low, c.ci_high, result.p_places)])
    return FactTable("Failure modes (the same winds and error model; chances as typed, excluding each other)",
                     ["Mode", "Chance", "From pad", "Descent", "Landing", "Energy", "P(outside), 95 %"], rows,
                     [0.25, 0.08, 0.17, 0.08, 0.08, 0.09, 0.25])


def model_table(result) -> FactTable:
    """P(outside) under each error model, and which drives the advice."""
    d = result.decision
    if not d:
        return FactTable("P(outside) by error model", ["Model", "P(outside), 95 %", "Verdict"],
                         [["no range boundary: nothing to compare", "", ""]], [1.0, 0.0, 0.0])
    return FactTable("P(outside) by error model", ["Model", "P(outside), 95 %", "Verdict"],
                     [[r.model.short, pct_band_short(r.p, r.ci_low, r.ci_high, d.places),
                       VERDICT_WORDS[r.verdict] + (" ◀ the advice" if r is d.driver else "")] for r in d.risks],
                     [0.3, 0.4, 0.3])


def tilt_words(answer, places: int = 2) -> str:
    """The Tilt sheet's answer in a line of the report: the best rod and its P(outside) beside
    the vertical rod's, or why the sheet is not of this run ("10° toward 270°: 0.31 % (vertical 2.4 %)")."""
    if answer.stale:   # why is in the JSON (rod_tilt.stale), and a run of other inputs says so in its notes
        return "the Tilt sheet is stale: run driftsheet tilt"
    b, v = answer.best, answer.vertical
    p = lambda t: f"{100 * t.p:.{places}f} %"
    if b.tilt_deg == 0:
        return f"vertical: {p(v)} (no tilt does better)"
    return f"{b.words()}: {p(b)} (vertical {p(v)})"


def report(result, run_at: str, book: str = "") -> Report:
    """The facts of the report of ``result``, run at ``run_at`` (UTC), from ``book``."""
    inp = result.inputs
    rso, td = result.rso, result.touchdown
    po = rso.outside
    offset = (f"{inp.apogee_offset_m:,.0f} m at {inp.apogee_offset_bearing_deg:.0f}° true"
              if inp.apogee_offset_m else "none (apogee over the pad)")
    point = result.apogee_point
    if point.flown:   # the ascent: flown in these winds, not typed
        offset += f", flown ({point.rod})"
    site = latlon_words(inp.launch_lat_deg, inp.launch_lon_deg) if inp.has_site else "not given"
    inputs = [
        Fact("Apogee / main deploy", f"{inp.apogee_ft:,.0f} / {inp.main_ft:,.0f} ft AGL"
                                     + (" (apogee flown)" if point.flown else "")),
        Fact("Launch site altitude", f"{inp.launch_alt_ft:,.0f} ft AMSL"),
        Fact("Launch site (WGS84)", site),
        Fact("Apogee from the pad", offset),
        Fact("Mass", f"{inp.mass_kg:g} kg"),
        Fact("Drogue", f"{inp.drogue_diameter_in:g} in, Cd {inp.drogue_cd:g}" if inp.drogue_diameter_in else "none"),
        Fact("Main", f"{inp.main_diameter_in:g} in, Cd {inp.main_cd:g}" if inp.main_diameter_in else "none"),
        Fact("Deploy", td.deployment.replace("dual deploy: ", "")),
        Fact("Range boundary", rso.boundary.describe()),
        Fact("Thresholds", f"P(outside) {inp.outside_threshold_pct:g} %, energy {inp.energy_threshold_j:g} J"),
    ]
    if result.rod_tilt is not None:   # the book's Tilt sheet: which way to tilt the rod
        inputs.append(Fact("Rod tilt, best", tilt_words(result.rod_tilt, result.p_places)))
    radii = rso.radii
    el = rso.pad_stats.ellipses[-1]
    pad_range = rso.pad_stats.range_m
    sw = result.surface
    d = result.decision
    named = bool(d and d.figures_note())   # the advice follows another model than these figures: say whose
    results = [
        Fact("P(outside), nominal" + (f" ({d.book_model.short})" if named else ""),
             pct_band(po.p, po.ci_low, po.ci_high, result.p_places) if po else "—"),
        *([Fact("  calibration's range", pct_interval(result.calibration.low, result.calibration.high,
                                                       result.p_places))] if result.calibration else []),
        Fact("Surface wind", f"{sw.mph:.1f} mph (limit {inp.surface_wind_limit_mph:g} mph)" if sw.known
             else "not known: limit not checked"),
        Fact("Mean pass, from pad", f"{rso.touchdown_range_m:,.0f} m at {rso.touchdown_bearing_deg:.0f}°"),
        Fact("How far: 99.7 % within", f"{radii[0.997]:,.0f} m of the pad (the map's circle)"),
        Fact("  50 % / 95 % within", f"{radii[0.5]:,.0f} / {radii[0.95]:,.0f} m of the pad"),
        Fact("± 3σ range from the pad", pad_range.band_text(" m").split(" (")[0]
             + (" (− 3σ clipped at 0)" if pad_range.clipped else "")),
        Fact("99.7 % ellipse, semi-axes", f"{el.semi_major_m:,.0f} × {el.semi_minor_m:,.0f} m, "
                                          + (f"axis {el.orientation_deg:.0f}°" if el.axis_determined
                                             else "nearly round")),
        Fact("Descent time", f"{td.descent_time_s:,.0f} s"),
        Fact("Landing speed", f"{td.landing_speed_ms:.1f} m/s"),
        Fact("Landing energy", rso.energy.brief(rso.keep_clear_m)),
    ]
    banner, head = headline(result)
    same = None
    if any(o.mode.same_as for o in result.modes):
        same = "+ the same descent for this rocket, chances added: " + "; ".join(
            f"{o.mode.label} + {', '.join(SPEC_OF[k].label.lower() for k in o.mode.same_as)}"
            for o in result.modes if o.mode.same_as)
    return Report(
        title="driftsheet — RSO report", book=book,
        lines=[f"Descent from {inp.apogee_ft:,.0f} ft AGL; {result.points:,} randomised passes; error model "
               f"{result.model.split(' (')[0].split(':')[0]} (in full below)",
               f"Winds: {result.wind_source.describe()}"],
        verdict=banner, headline=head, advice=result.advice,
        inputs=inputs, results=results, modes=mode_table(result), models=model_table(result), same_note=same,
        results_title="Results (around the pad" + ("; the nominal descent's" if result.failures_set else "") + ")",
        warnings=list(result.warnings),
        results_note=("The 99.7 % radius is the one distance from the pad, the one to keep people beyond; the "
                      "± 3σ range is the spread of the landings' distances, and the ellipse their shape round their "
                      "own mean, not the pad."),
        run_line=f"Seed {result.seed}.  Run {run_at} UTC.  driftsheet {__version__}.  The error model in full: page 2.",
        footer=[f"Model: {result.model}.  Seed {result.seed}.  Run {run_at} UTC.  driftsheet {__version__}.",
                DISCLAIMER])
