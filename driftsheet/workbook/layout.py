"""The one declaration of the workbook layout: sheets, areas, cells, defined names, labels,
units and defaults.

The template builder, the openpyxl reader/writer and the xlwings reader/writer all take
their positions from here; labels, units and defaults of inputs come from
:data:`driftsheet.inputs.SPECS`. Moving an area is a one-line change of its anchor.

Inputs are read by their defined names (equal to the input keys), so a user may move areas
about in their own book; results are written relative to the defined name ``results``.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any, Callable

import datetime as _dt
import math

from ..model.failures import MODE_SPECS
from ..model.wording import percent_format
from ..model.inputs import DESCENT_INPUT_KEYS, DESCENT_KEYS, ROCKET_DATA_KEYS, SPEC_BY_KEY, Spec
from ..xlsx import a1

if TYPE_CHECKING:
    from ..model.simulate import Result
    from ..model.stats import Summary

MAIN_SHEET = "Input & Output"
RANGE_SHEET = "Range"               # the range boundary and launch area polygons
TUNING_SHEET = "Model tuning"       # the model's tuning and the error model
#: The sheets of the template's inputs, in the book's order: the main sheet holds what a
#: flight needs and the Results; the other two what a range and an expert set once.
INPUT_SHEETS = (MAIN_SHEET, RANGE_SHEET, TUNING_SHEET)
WIND_SHEET = "Plot 1 - Wind Profile"
DESCENT_SHEET = "Plot 2 - Descent"
POINTS_SHEET = "Landing Points"
REPORT_SHEET = "Report"
CALIBRATION_SHEET = "Calibration"   # driftsheet calibrate's fitted values
VERIFICATION_SHEET = "Verification"   # driftsheet verify's table and coverage chart
LIMITS_SHEET = "Limits"   # driftsheet limits: the apogee limit (by hour) and the best pad
DESIGN_SHEET = "Design"   # driftsheet import: where the rocket's inputs came from
ASCENT_SHEET = "Ascent"   # driftsheet import: the ascent's thrust, mass and drag tables
TILT_SHEET = "Tilt"       # driftsheet tilt: which way to tilt the rod
#: Sheets driftsheet owns: replaced on every run.
OUTPUT_SHEETS = (WIND_SHEET, DESCENT_SHEET, POINTS_SHEET, REPORT_SHEET)
#: The hidden sheet that records which sheets and cells driftsheet owns in this book.
RECORD_SHEET = "_driftsheet"
#: Where the winds came from (driftsheet wind), and the ensemble's members.
FORECAST_SHEET = "Forecast"
ENSEMBLE_SHEET = "Ensemble Winds"
#: On those sheets: the provenance from row 1, the table of levels from this header row.
FORECAST_TABLE_ROW = 16
#: driftsheet window: the hours of the launch window, their table from this header row (its
#: facts above it, what the verdicts are judged against among them), and its two charts
#: (P(outside), touchdown range against time) below it.
WINDOW_SHEET = "Launch Window"
WINDOW_TABLE_ROW = 20
#: The window's two charts, side by side below its table (so that the sheet prints one page
#: wide at the table's width): the first from column A, the second from column F, the first's
#: right edge (from G, they took a wider page than the table and printed it at 7 pt).
WINDOW_CHART_COLS = (1, 6)


def window_chart_anchors(hours: int) -> tuple[str, str]:
    """Where the window's charts go: two rows below the table of ``hours`` hours (its header
    and units rows above them)."""
    row = WINDOW_TABLE_ROW + 2 + hours + 2
    return tuple(f"{a1.column_letters(c)}{row}" for c in WINDOW_CHART_COLS)

#: Every sheet driftsheet may own in a book, and so write whole. A sheet of one of these
#: names counts as driftsheet's only where the record lists it and carries driftsheet's marker.
OWNED_SHEETS = (WIND_SHEET, DESCENT_SHEET, POINTS_SHEET, REPORT_SHEET, RECORD_SHEET, FORECAST_SHEET, ENSEMBLE_SHEET,
                WINDOW_SHEET, CALIBRATION_SHEET, VERIFICATION_SHEET, LIMITS_SHEET, DESIGN_SHEET, ASCENT_SHEET,
                TILT_SHEET)

TITLE_CELL = "B1"

# driftsheet's own sheets: where each table starts (its header row; tables start at row 1),
# where each chart and picture is anchored, and where notes go.
WIND_F214_COL, WIND_PROFILE_COL = 1, 9                 # Plot 1: F214 rows, the 100 ft profile
WIND_CHARTS = ("P2", "P24")                            # speed, direction against altitude
DESCENT_TABLE_COL = 1                                  # Plot 2: the mean pass per slice
DESCENT_CHARTS = ("Q2", "Q24")                         # descent time, velocity against altitude
POINTS_TABLE_COL = 1           # Landing Points: every pass from A, then the chart's data, the markers, the note
POINTS_TABLE_COLUMNS = ("Pass", "East", "North", "Range", "Bearing", "East of pad", "North of pad")
#: Where Landing Points lists the passes, in words ("columns A to G").
POINTS_TABLE_WORDS = (f"columns {a1.column_letters(POINTS_TABLE_COL)} to "
                      f"{a1.column_letters(POINTS_TABLE_COL + len(POINTS_TABLE_COLUMNS) - 1)}")
POINTS_MARKS_COLUMNS = ("Marker", "East", "North")
POINTS_MARKS = ("Sub-apogee point", "Mean-pass touchdown", "Scatter mean", "Pad")
#: Room for the F214 table (blank rows are ignored): every level of a real sounding up to the
#: F214's 60,000 ft, with room to spare (Boise's of 9 December 2010 at 12Z has 81). A book made
#: with fewer rows keeps them: `driftsheet wind` fills the room it has and says what it lost.
F214_ROWS = 100
CHART_MAX_POINTS = 2000      # the scatter chart plots at most this many landings
CHART_SIZE_CM = (16.0, 16.0)  # the scatter chart, square so both axes share a scale
SCATTER_TITLE = "Landing scatter around the sub-apogee point"   # its title, and (after "driftsheet ") its name
def rows_of_cm(height_cm: float) -> int:
    """Rows a shape ``height_cm`` tall covers at Excel's default row height (15 pt, 0.529 cm)."""
    return math.ceil(height_cm / (15 / 72 * 2.54))


#: Rows the scatter chart covers.
CHART_ROWS = rows_of_cm(CHART_SIZE_CM[1])
POINTS_HEADER_ROWS = 2       # Landing Points: header and units rows
POINTS_COLUMN_WIDTH = 12     # Landing Points: every column's width (characters)
RESULTS_NAME = "results"     # defined name of the Results area's top-left cell
BUTTON_CELLS = "Q1:S2"       # the .xlsm's "Press to Run" button covers these cells


#: The paper every sheet prints on: A4 (the file's paperSize, Excel's XlPaperSize).
PAPER_A4 = 9
#: Page margins (inches): left, right, top, bottom, header, footer.
MARGINS = (0.3, 0.3, 0.6, 0.6, 0.3, 0.3)
#: The main sheet's: narrow enough that its inputs and Results print on two pages at 8 pt or more.
NARROW_MARGINS = (0.25, 0.25, 0.45, 0.45, 0.2, 0.2)


@dataclass(frozen=True)
class PrintSetup:
    """How a sheet prints: orientation, pages wide and tall to fit (0: as many as it takes),
    the print area (None: the whole sheet), the rows repeated on every page, the page's
    margins (:data:`MARGINS`), the rows a new page starts after and the columns repeated on
    every page."""

    landscape: bool = True
    fit_width: int = 1
    fit_height: int = 0
    area: str | None = None
    title_rows: str | None = None
    margins: tuple[float, ...] = MARGINS
    breaks_after: tuple[int, ...] = ()
    title_cols: str | None = None     # the columns repeated on every page ("A:A")
    paper: int = PAPER_A4             # the paper it prints on (the file's paperSize)


# ---------------------------------------------------------------------- input areas
@dataclass(frozen=True)
class InputArea:
    """A labelled block of single-value inputs: title at ``anchor``, then one row per key
    with label, value, unit in three columns."""

    title: str
    anchor: str
    keys: tuple[str, ...]
    sheet: str = MAIN_SHEET

    def cell(self, key: str) -> str:
        row, col = a1.rc(self.anchor)
        return a1.ref(row + 1 + self.keys.index(key), col + 1)

    @property
    def height(self) -> int:
        return 1 + len(self.keys)

    def specs(self) -> list[Spec]:
        return [SPEC_BY_KEY[k] for k in self.keys]


@dataclass(frozen=True)
class TableArea:
    """A table input (the F214 rows, the range polygon): title at ``anchor``, a header row,
    a units row, then ``rows`` rows. The defined name covers the data rows."""

    title: str
    anchor: str
    key: str
    rows: int
    columns: tuple[str, ...]
    units: tuple[str, ...]
    sheet: str = MAIN_SHEET

    def data_range(self) -> str:
        row, col = a1.rc(self.anchor)
        return f"{a1.ref(row + 3, col)}:{a1.ref(row + 2 + self.rows, col + len(self.columns) - 1)}"

    def spec(self) -> Spec:
        return SPEC_BY_KEY[self.key]

    @property
    def height(self) -> int:
        return 3 + self.rows


def _stack(sheet: str, column: str, first_row: int, *areas):
    """Areas of ``sheet`` one below the other from ``first_row`` with a blank row between:
    each is made from its anchor, so an area that grows moves every area below it."""
    out, row = [], first_row
    for make in areas:
        area = replace(make(f"{column}{row}"), sheet=sheet)
        out.append(area)
        row += area.height + 1
    return out


POLYGON_COLUMNS = ("East", "North", "Latitude", "Longitude")
POLYGON_UNITS = ("m from pad", "m from pad", "° N", "° E")
F214_COLUMNS = ("Alt (k ft)", "Heading", "Variable", "Speed")
F214_UNITS = ("kft AMSL", "° true FROM or VRB", "1 = VRB", "kt")
#: The main sheet: the F214 rows, then what a flight needs, in the paper's order, down the
#: column beside the Results area (the sheet prints one page wide, as many tall as they take).
F214_AREA, *_MAIN_AREAS = _stack(
    MAIN_SHEET, "B", 3,
    lambda a: TableArea("F214 Input", a, "f214_input", F214_ROWS, F214_COLUMNS, F214_UNITS),
    lambda a: InputArea("Descent Input", a, DESCENT_INPUT_KEYS),
    lambda a: InputArea("Rocket Data", a, ROCKET_DATA_KEYS),
    lambda a: InputArea("Prog Data", a, ("points", "launch_alt_ft", "seed")),
    lambda a: InputArea("Atmospheric Density Model", a, ("pressure_mb", "density0", "temp0_k", "lapse_k_per_km",
                                                         "gas_constant", "gravity")),
    lambda a: InputArea("Launch site and range", a, ("apogee_offset_m", "apogee_offset_bearing_deg", "launch_lat_deg",
                                                     "launch_lon_deg", "range_radius_m", "launch_area_radius_m",
                                                     "outside_threshold_pct",
                                                     "energy_threshold_j", "surface_wind_limit_mph", "surface_wind_kt",
                                                     "surface_wind_from_deg")),
    lambda a: InputArea("Failure modes", a, ("p_main_fails_pct", "p_drogue_fails_pct", "p_nothing_opens_pct")),
)
#: The Range sheet: the polygons a range is given by, where a radius will not do.
RANGE_AREA, LAUNCH_AREA = _stack(
    RANGE_SHEET, "B", 3,
    lambda a: TableArea(f"Range boundary polygon (or a radius on '{MAIN_SHEET}')", a, "range_polygon", 30,
                        POLYGON_COLUMNS, POLYGON_UNITS),
    lambda a: TableArea(f"Launch area polygon (or a radius on '{MAIN_SHEET}')", a, "launch_area_polygon", 12,
                        POLYGON_COLUMNS, POLYGON_UNITS),
)
#: The Model tuning sheet: the paper's tunable numbers and the error model.
_TUNING_AREAS = _stack(
    TUNING_SHEET, "B", 3,
    lambda a: InputArea("Model tuning", a, ("slice_ft", "sigma_speed_low_ms", "sigma_speed_high_ms",
                                            "sigma_boundary_ft", "sigma_dir_deg", "var_speed_factor", "var_dir_deg",
                                            "k_random", "k_variability", "correlation_ft",
                                            "auto_radius_tol_pct", "auto_p_tol_pp", "auto_max_points",
                                            "compare_max_points",
                                            "plot_halfwidth_m")),
    lambda a: InputArea("Error model", a, ("error_model", "advice_rule", "sigma_deep_ms", "sigma_local_ms",
                                           "local_length_ft", "tail_dof", "sigma_scale_low", "sigma_scale_high",
                                           "sigma_growth_ms_per_h", "forecast_age_h")),
    lambda a: InputArea("Ascent", a, ("ascent", "rod_length_m", "rod_tilt_deg", "rod_bearing_deg", "ascent_cd",
                                      "tilt_max_deg", "weathercock", "ascent_margin_cal", "ascent_cn_alpha")),
)
INPUT_AREAS = tuple(_MAIN_AREAS) + tuple(_TUNING_AREAS)
TABLE_AREAS = {a.key: a for a in (F214_AREA, RANGE_AREA, LAUNCH_AREA)}
#: Every area of each input sheet, in the sheet's order down the page.
AREAS_OF_SHEET = {name: tuple(a for a in (F214_AREA, *INPUT_AREAS, RANGE_AREA, LAUNCH_AREA) if a.sheet == name)
                  for name in INPUT_SHEETS}


def last_row(area: "InputArea | TableArea") -> int:
    """The last row an input area takes."""
    return a1.rc(area.anchor)[0] + area.height - 1


#: The last row of the main sheet's input areas.
INPUTS_LAST_ROW = max(last_row(a) for a in AREAS_OF_SHEET[MAIN_SHEET])
AREA_OF_KEY = {k: a for a in INPUT_AREAS for k in a.keys}


#: The input and results sheet prints one page wide with its title rows on every page; each
#: plot sheet prints its charts on one page; Landing Points prints only its summary (the
#: markers and the note, never the million rows); the Report is one A4 page.
PRINT = {
    RANGE_SHEET: PrintSetup(False, 1, 1),
    TUNING_SHEET: PrintSetup(True, 1, 1),
    WIND_SHEET: PrintSetup(True, 1, 1, "P1:Z44"),
    DESCENT_SHEET: PrintSetup(True, 1, 1, "Q1:AA44"),
    # Landing Points: its print area follows its tables (points_layout)
}




def beside(col: int, width: int) -> int:
    """The first column of a table placed beside one of ``width`` columns from ``col``, with
    one blank column between them (every table of driftsheet's sheets is placed so)."""
    return col + width + 1


@dataclass(frozen=True)
class PointsLayout:
    """Where the tables of the Landing Points sheet go: every pass from column A, the chart's
    data (which grows with the failure modes flown) one column after it, the markers one
    after that, and the note beside the markers; one blank column between each."""

    chart_columns: int

    @property
    def chart_col(self) -> int:
        return beside(POINTS_TABLE_COL, len(POINTS_TABLE_COLUMNS))

    @property
    def marks_col(self) -> int:
        return beside(self.chart_col, self.chart_columns)

    @property
    def note(self) -> tuple[int, int]:
        return 1, beside(self.marks_col, len(POINTS_MARKS_COLUMNS))

    @property
    def chart_anchor(self) -> str:
        """The scatter chart's top-left cell: below the markers, one row clear."""
        return a1.ref(2 + len(POINTS_MARKS) + 2, self.marks_col)

    def print_setup(self, note_chars: int = 0) -> PrintSetup:
        """The markers, the note (whole: columns of 12 characters enough for ``note_chars``)
        and the chart: never the million rows, nor the chart's data."""
        rows = a1.rc(self.chart_anchor)[0] + CHART_ROWS
        right = self.note[1] + max(8, math.ceil(note_chars / POINTS_COLUMN_WIDTH))
        return PrintSetup(True, 1, 1, f"{a1.ref(1, self.marks_col)}:{a1.ref(rows, right)}")


def input_cell(key: str) -> str:
    """The template's cell of a single-value input (the defined name may point elsewhere)."""
    return AREA_OF_KEY[key].cell(key)


def input_sheet(key: str) -> str:
    """The template's sheet of an input (a single value or a table)."""
    return (TABLE_AREAS.get(key) or AREA_OF_KEY[key]).sheet


# ---------------------------------------------------------------------- results area
@dataclass(frozen=True)
class RunInfo:
    """What the Run section says besides the model: when (UTC), which driftsheet, and how
    many landings the chart and the Landing Points sheet hold."""

    at: str
    version: str
    chart_note: str
    chart_points: int
    listed_points: int

    def to_dict(self) -> dict:
        return dict(at=self.at, version=self.version, chart_note=self.chart_note, chart_points=self.chart_points,
                    listed_points=self.listed_points)


def run_info(points: int, now: _dt.datetime | None = None, failures: bool = False) -> RunInfo:
    """When a run of ``points`` passes was (UTC), and how many of its landings the chart and
    the Landing Points sheet hold. With failure modes flown (``failures``) the sheet lists the
    nominal descent's landings, and each mode's plotted ones beside them: the note says so."""
    from .. import __version__
    from .. import utc
    now = now or utc.now()
    shown = min(points, CHART_MAX_POINTS)
    listed = min(points, a1.MAX_ROWS - POINTS_HEADER_ROWS)
    which = "nominal " if failures else ""
    note = (f"all {points:,} {which}landings plotted" if shown == points else
            f"{shown:,} of {points:,} {which}landings plotted ({POINTS_TABLE_WORDS} list every {which}landing)")
    if failures:
        note += f"; each failure mode's {'' if shown == points else 'first '}{shown:,} beside them"
    if listed < points:
        note += f"; {POINTS_TABLE_WORDS} list the first {listed:,} (Excel's row limit)"
    return RunInfo(now.strftime("%Y-%m-%d %H:%M:%S"), __version__, note, shown, listed)


#: The value of a result line, from the typed result and the run.
Getter = Callable[["Result", RunInfo], Any]

#: The paper's "Results +/-3 sigma" (and the same around the pad): rows of (name stem,
#: label, unit, the Summary shown).
STATS_COLUMNS = (("mean", "Mean"), ("sd", "σ"), ("minus_3sd", "Mean − 3σ"), ("plus_3sd", "Mean + 3σ"),
                 ("min", "Min"), ("max", "Max"))
STATS_ROWS: tuple[tuple[str, str, str, Callable[["Result"], "Summary"]], ...] = (
    ("range", "Range", "m", lambda r: r.scatter.range_m),
    ("bearing", "Bearing", "° true", lambda r: r.scatter.bearing_deg),
    ("pad_range", "Range from the pad", "m", lambda r: r.rso.pad_stats.range_m),
    ("pad_bearing", "Bearing from the pad", "° true", lambda r: r.rso.pad_stats.bearing_deg))


def stats_unit(unit: str, summary: "Summary | None") -> str:
    """A ±3σ row's unit, and how to read it where it needs saying: a bearing's min and max are
    the ends of the arc (clockwise from min to max) that holds every landing, and its ±3σ band
    holds every bearing where 3σ reaches 180°; a range's mean − 3σ below 0 shows as 0. (Wrapped
    in its column, the row as tall as it takes.)"""
    if summary is None:
        return unit
    if summary.circular:
        return f"{unit}; min to max: the arc clockwise" + ("; ±3σ holds every bearing (3σ ≥ 180°)"
                                                           if summary.whole_circle else "")
    if summary.clipped:
        return f"{unit}; mean − 3σ, {summary.unclipped:,.0f} {unit}, shown as 0"
    return unit


@dataclass(frozen=True)
class ResultLine:
    """One labelled result value: label, value, unit; defined name ``name``. ``value``
    reads it from the typed result and the run; ``fmt`` is its number format, or makes it
    from the result (a figure beside a limit shows the digits that tell them apart)."""

    name: str
    label: str
    unit: str
    value: Getter
    fmt: str | Callable[["Result"], str] = "0.0"

    def number_format(self, result: "Result | None") -> str:
        if isinstance(self.fmt, str):
            return cell_format(self.fmt, places_of(result))
        return self.fmt(result) if result is not None else "0.0"


#: The number format of a P(outside) cell: a per cent to the decimals that keep the run's
#: bounds true against its threshold (``Result.p_places``: two, or more near the threshold).
P_OUTSIDE = "P(outside)"


def places_of(result: "Result | None") -> int:
    """The decimals of a run's P(outside) cells (two in a template, with no run)."""
    return result.p_places if result is not None else 2


def cell_format(fmt: str, places: int = 2) -> str:
    """A declared number format as written: :data:`P_OUTSIDE` made Excel's per cent to the
    run's ``places`` decimals (``Result.p_places``), any other as declared."""
    return percent_format(places) if fmt == P_OUTSIDE else fmt


def _wind_format(r: "Result") -> str:
    """The surface wind's number format: the decimals its text beside the limit takes."""
    if not r.surface.known:
        return "0.0"
    decimals = r.surface.mph_text(r.inputs.surface_wind_limit_mph).partition(".")[2]
    return "0." + "0" * len(decimals) if decimals else "0"


def _outside(attr: str) -> Getter:
    return lambda r, run: getattr(r.rso.outside, attr) if r.rso.outside else None


def _se(attr: str) -> Getter:
    return lambda r, run: getattr(r.convergence.standard_errors, attr)


MEAN_PASS_LINES = (
    ResultLine("result_mean_pass_east_m", "Touchdown east", "m", lambda r, run: r.touchdown.east_m),
    ResultLine("result_mean_pass_north_m", "Touchdown north", "m", lambda r, run: r.touchdown.north_m),
    ResultLine("result_mean_pass_range_m", "Touchdown range", "m", lambda r, run: r.touchdown.range_m),
    ResultLine("result_mean_pass_bearing_deg", "Touchdown bearing", "° true", lambda r, run: r.touchdown.bearing_deg),
    ResultLine("result_descent_time_s", "Descent time", "s", lambda r, run: r.touchdown.descent_time_s),
    ResultLine("result_landing_speed_ms", "Landing speed", "m/s", lambda r, run: r.touchdown.landing_speed_ms, "0.00"),
    ResultLine("result_landing_energy_j", "Landing energy ½mv²", "J", lambda r, run: r.touchdown.landing_energy_j),
    ResultLine("result_deployment", "Deployment", "", lambda r, run: r.touchdown.deployment, "@"),
)
SCATTER_LINES = (
    ResultLine("result_mean_east_m", "Scatter mean east", "m", lambda r, run: r.scatter.mean_east_m),
    ResultLine("result_mean_north_m", "Scatter mean north", "m", lambda r, run: r.scatter.mean_north_m),
    ResultLine("result_sd_east_m", "σ east", "m", lambda r, run: r.scatter.sd_east_m),
    ResultLine("result_sd_north_m", "σ north", "m", lambda r, run: r.scatter.sd_north_m),
    ResultLine("result_corr_en", "Correlation E–N", "", lambda r, run: r.scatter.corr_en, "0.000"),
)
RSO_LINES = (
    ResultLine("result_advice", "Go/no-go advice", "", lambda r, run: r.advice, "@"),
    ResultLine("result_p_outside", "P(outside), nominal descent", "", _outside("p"), P_OUTSIDE),
    ResultLine("result_p_outside_ci_low", "  95 % interval, low", "", _outside("ci_low"), P_OUTSIDE),
    ResultLine("result_p_outside_ci_high", "  95 % interval, high", "", _outside("ci_high"), P_OUTSIDE),
    ResultLine("result_p_outside_calibration", "  calibration's range", "",
               lambda r, run: r.calibration.text(r.p_places) if r.calibration else None, "@"),
    ResultLine("result_boundary", "Range boundary", "", lambda r, run: r.rso.boundary.describe(), "@"),
    ResultLine("result_pad_touchdown_range_m", "Mean-pass touchdown from the pad", "m",
               lambda r, run: r.rso.touchdown_range_m),
    ResultLine("result_pad_touchdown_bearing_deg", "  bearing from the pad", "° true",
               lambda r, run: r.rso.touchdown_bearing_deg),
    ResultLine("result_radius_50_m", "Radius round the pad holding 50 %", "m", lambda r, run: r.rso.radii[0.5]),
    ResultLine("result_radius_95_m", "  holding 95 %", "m", lambda r, run: r.rso.radii[0.95]),
    ResultLine("result_radius_99_m", "  holding 99 %", "m", lambda r, run: r.rso.radii[0.99]),
    ResultLine("result_radius_997_m", "  holding 99.7 %", "m", lambda r, run: r.rso.radii[0.997]),
    ResultLine("result_energy_verdict", "Landing energy", "", lambda r, run: r.rso.energy_advice, "@"),
    ResultLine("result_surface_wind_mph", "Surface wind at the launch site", "mph", lambda r, run: r.surface_wind_mph,
               _wind_format),
    ResultLine("result_surface_wind_source", "  taken from", "", lambda r, run: r.surface.source, "@"),
)
#: The containment ellipses' table: (Ellipse attribute, header, number format).
ELLIPSE_COLUMNS = (("probability", "Holds", "0.0%"), ("semi_major_m", "Semi-major m", "0.0"),
                   ("semi_minor_m", "Semi-minor m", "0.0"), ("orientation_deg", "Axis ° true", "0.0"),
                   ("inside_fraction", "Share inside", "0.0%"), ("orientation_se_deg", "Axis ± °", "0.0"))
RUN_LINES = (
    ResultLine("result_points", "Points (randomised passes)", "", lambda r, run: r.scatter.points, "#,##0"),
    ResultLine("result_points_mode", "Number of points", "", lambda r, run: r.convergence.mode, "@"),
    ResultLine("result_se_mean_east_m", "Standard error: scatter mean east", "m", _se("mean_east_m"), "0.00"),
    ResultLine("result_se_range_sd_m", "Standard error: σ of range", "m", _se("range_sd_m"), "0.00"),
    ResultLine("result_se_radius_997_m", "Standard error: 99.7 % radius", "m", _se("radius_997_m"), "0.00"),
    ResultLine("result_se_p_outside", "Standard error: P(outside)", "", _se("p_outside"), "0.000%"),
    ResultLine("result_seed", "Seed used", "", lambda r, run: r.seed, "0"),
    ResultLine("result_passes_source", "Points and seed from", "", lambda r, run: r.passes_source, "@"),
    ResultLine("result_model", "Wind-error model", "", lambda r, run: r.model, "@"),
    ResultLine("result_wind_source", "Wind source", "", lambda r, run: r.wind_source.describe(), "@"),
    ResultLine("result_rocket_source", "Rocket from", "", lambda r, run: r.rocket_source, "@"),
    ResultLine("result_apogee", "Apogee (the descent starts)", "", lambda r, run: r.apogee_point.describe(), "@"),
    ResultLine("result_run_at", "Run at (UTC)", "", lambda r, run: run.at, "@"),   # no unit cell: it shows whole
    ResultLine("result_version", "driftsheet version", "", lambda r, run: run.version, "@"),
    ResultLine("result_chart_note", "Scatter chart", "", lambda r, run: f"on '{POINTS_SHEET}': {run.chart_note}", "@"),
)
WARNING_ROWS = 8

#: The failure-mode table: one column per mode (docs/MODEL.md "Failure modes"), then the
#: combined column. Rows: (name stem, label, unit, number format).
MODE_KEYS = tuple(s.key for s in MODE_SPECS)
MODE_ROWS = (
    ("probability", "Probability", "", "0.00%"),
    ("deployment", "Descent", "", "@"),
    ("pad_range_m", "Touchdown from the pad", "m", "#,##0"),
    ("pad_bearing_deg", "  bearing from the pad", "° true", "0"),
    ("descent_time_s", "Descent time", "s", "0"),
    ("landing_speed_ms", "Landing speed", "m/s", "0.0"),
    ("landing_energy_j", "Landing energy ½mv²", "J", "#,##0.0"),   # a tenth, as the mean pass's: 20.4 J is not 20
    ("energy_verdict", "  against the threshold", "", "@"),
    ("p_outside", "P(landing outside the range)", "", P_OUTSIDE),
    ("p_outside_ci_low", "  95 % interval, low", "", P_OUTSIDE),
    ("p_outside_ci_high", "  95 % interval, high", "", P_OUTSIDE),
    ("radius_997_m", "Radius round the pad holding 99.7 %", "m", "#,##0"),
    ("ellipse_major_m", "99.7 % ellipse: semi-major", "m", "#,##0"),
    ("ellipse_minor_m", "  semi-minor", "m", "#,##0"),
    ("ellipse_orientation_deg", "  major axis", "° true", "0"),
    ("ellipse_orientation_se_deg", "  major axis ± (1 σ)", "°", "0"),
)
#: Rows of the failure-mode table that the combined column fills.
COMBINED_ROWS = ("probability", "p_outside", "p_outside_ci_low", "p_outside_ci_high")
#: The error-model table (docs/MODEL.md "Advice by error model"): at most this many models.
ERROR_MODEL_ROWS = 5
ERROR_MODEL_COLUMNS = (("p", "P(outside)", P_OUTSIDE), ("ci_low", "95 % low", P_OUTSIDE), ("ci_high", "95 % high", P_OUTSIDE),
                       ("verdict", "Verdict", "@"), ("driver", "Drives advice", "@"), ("points", "Passes", "#,##0"))


@dataclass(frozen=True)
class ResultsLayout:
    """Positions of every result cell, relative to the Results area's top-left cell.
    Sections follow each other down the area with a blank row between them."""

    anchor: str = "H3"

    def _at(self, dr: int, dc: int) -> tuple[int, int]:
        r, c = a1.rc(self.anchor)
        return r + dr, c + dc

    # row offsets of each section (each starts with its title or header row); the scatter's
    # lines stand beside the mean pass's, SIDE_COL columns right (its labels short, its values
    # numbers), so that the area prints on two pages with the inputs
    SIDE_COL = 3
    STATS_AT = 1
    MEAN_PASS_AT = STATS_AT + 1 + len(STATS_ROWS) + 1
    SCATTER_AT = MEAN_PASS_AT
    ELLIPSE_AT = MEAN_PASS_AT + 1 + max(len(MEAN_PASS_LINES), len(SCATTER_LINES)) + 1   # title, header, 3 rows
    RSO_AT = ELLIPSE_AT + 2 + 3 + 1
    MODES_AT = RSO_AT + 1 + len(RSO_LINES) + 1               # title, header, rows
    MODELS_AT = MODES_AT + 2 + len(MODE_ROWS) + 1             # title, header, rows
    RUN_AT = MODELS_AT + 2 + ERROR_MODEL_ROWS + 1
    WARN_AT = RUN_AT + 1 + len(RUN_LINES) + 1
    WIDTH = 1 + len(STATS_COLUMNS) + 1
    HEIGHT = WARN_AT + 1 + WARNING_ROWS
    #: (row offset, column offset, title, lines) of each section of label, value, unit lines.
    SECTIONS = ((MEAN_PASS_AT, 0, "Mean pass (no randomness)", MEAN_PASS_LINES),
                (SCATTER_AT, SIDE_COL, "Scatter of the randomised passes", SCATTER_LINES),
                (RSO_AT, 0, "For the RSO: around the pad and the range", RSO_LINES),
                (RUN_AT, 0, "Run", RUN_LINES))

    def title(self) -> tuple[int, int]:
        return self._at(0, 0)

    def stats_cell(self, row_i: int, col_i: int) -> tuple[int, int]:
        return self._at(self.STATS_AT + 1 + row_i, 1 + col_i)

    def line_cell(self, section_at: int, i: int, col: int = 0) -> tuple[int, int]:
        """Label cell of line i in a section (``col`` columns right of the area's first);
        the value is one column right, unit two."""
        return self._at(section_at + 1 + i, col)

    def ellipse_cell(self, row_i: int, col_i: int) -> tuple[int, int]:
        return self._at(self.ELLIPSE_AT + 2 + row_i, 1 + col_i)

    def mode_cell(self, row_i: int, mode_i: int) -> tuple[int, int]:
        """Row ``row_i`` of :data:`MODE_ROWS`, column of mode ``mode_i`` (4 = combined)."""
        return self._at(self.MODES_AT + 2 + row_i, 1 + mode_i)

    def model_cell(self, row_i: int, col_i: int) -> tuple[int, int]:
        """Error model ``row_i``, column ``col_i`` of :data:`ERROR_MODEL_COLUMNS` (-1: its name)."""
        return self._at(self.MODELS_AT + 2 + row_i, 1 + col_i)

    def warning_cell(self, i: int) -> tuple[int, int]:
        return self._at(self.WARN_AT + 1 + i, 0)

    def names(self) -> dict[str, tuple[int, int]]:
        """Every result defined name and its cell."""
        out = {}
        for i, (stem, *_rest) in enumerate(STATS_ROWS):
            for j, (col, _) in enumerate(STATS_COLUMNS):
                out[f"result_{stem}_{col}"] = self.stats_cell(i, j)
        for at, col, _title, lines in self.SECTIONS:
            for i, line in enumerate(lines):
                r, c = self.line_cell(at, i, col)
                out[line.name] = (r, c + 1)
        for i in range(3):
            for j, (col, _, _) in enumerate(ELLIPSE_COLUMNS):
                out[f"result_ellipse{i + 1}_{col}"] = self.ellipse_cell(i, j)
        for i, (stem, *_rest) in enumerate(MODE_ROWS):
            for j, key in enumerate(MODE_KEYS):
                out[f"result_{key}_{stem}"] = self.mode_cell(i, j)
            if stem in COMBINED_ROWS:
                out[f"result_combined_{stem}"] = self.mode_cell(i, len(MODE_KEYS))
        for i in range(ERROR_MODEL_ROWS):
            out[f"result_error_model{i + 1}"] = self.model_cell(i, -1)
            for j, (col, _, _) in enumerate(ERROR_MODEL_COLUMNS):
                out[f"result_error_model{i + 1}_{col}"] = self.model_cell(i, j)
        out["result_warnings"] = self.warning_cell(0)
        return out


RESULTS = ResultsLayout()
#: The last row of the Results area at the layout's place.
RESULTS_LAST_ROW = a1.rc(RESULTS.anchor)[0] + ResultsLayout.HEIGHT - 1
#: The main sheet prints its inputs and the Results area (columns A to the Results' last)
#: landscape one page wide, on as many pages as its rows take, the title row on each: Calibri
#: 11 at 7 pt or more (tests/workbook/test_workbook.py works the scale out as Excel and
#: LibreOffice do). A long text wraps in its cell (merged across the area where it is a
#: line's value) and its row grows to hold it: nothing is cut at the page's edge.
PRINT[MAIN_SHEET] = PrintSetup(True, 1, 0, f"A1:{a1.column_letters(a1.rc(RESULTS.anchor)[1] + ResultsLayout.WIDTH - 1)}"
                                           f"{max(INPUTS_LAST_ROW, RESULTS_LAST_ROW)}", "1:1", NARROW_MARGINS)
#: Column widths (characters) of the main sheet: the Results columns I to M hold every header
#: of the Results area whole (the failure modes' short names among them, J and K) and a run's
#: date; the units (D) and notes (E) wrap in theirs, each row as tall as its longest; and
#: columns A to O (the inputs and the Results) print one landscape page wide at 7 pt or more
#: (PRINT), as Excel and LibreOffice both count a column's width.
MAIN_WIDTHS = {1: 1, 2: 29, 3: 11, 4: 20, 5: 26, 6: 1, 7: 1, 8: 32, 9: 13, 10: 17, 11: 19, 12: 13, 13: 15, 14: 10,
               15: 12}


def results_width(offset: int) -> float:
    """The width of the Results area's column ``offset`` from its first (as the template has it)."""
    return MAIN_WIDTHS[a1.rc(RESULTS.anchor)[1] + offset]


#: Rows and columns the Results area takes from its top-left cell.
RESULTS_EXTENT = (ResultsLayout.HEIGHT, ResultsLayout.WIDTH)


# ---------------------------------------------------------------------- flights workbook (calibration)
FLIGHTS_SHEET = "Flights"
FLIGHT_F214_SHEET = "Flight F214"
#: Columns of the Flights sheet: input keys (labels and units from the input declaration)
#: and the observed landing. Row 1 holds labels, row 2 the keys, flights from row 3.
FLIGHT_INPUT_KEYS = DESCENT_KEYS + ROCKET_DATA_KEYS + ("launch_alt_ft", "apogee_offset_m", "apogee_offset_bearing_deg",
                                                     "launch_lat_deg", "launch_lon_deg", "forecast_age_h")
#: Columns a Flights sheet may add, read where present: a rocket's deploy delay after apogee, and
#: the forecast error's setting the flights are judged under (calibrate's "current setting";
#: verify's forecast model), else the defaults.
FLIGHT_OPTIONAL_KEYS = ("apogee_deploy_delay_s", "sigma_deep_ms", "sigma_local_ms", "local_length_ft", "tail_dof",
                        "sigma_scale_low", "sigma_scale_high", "sigma_growth_ms_per_h")
FLIGHT_OBSERVED = (("landed_east_m", "Landed east of the pad", "m"), ("landed_north_m", "Landed north of the pad", "m"),
                   ("landed_lat_deg", "or landed latitude", "°"), ("landed_lon_deg", "and longitude", "° E"))
FLIGHT_F214_COLUMNS = (("flight", "Flight", ""), ("alt_kft", "Alt", "k ft AMSL"),
                       ("heading", "Heading FROM", "° true or VRB"), ("variable", "Variable", "1 = VRB"),
                       ("speed_kt", "Speed", "kt"))
FLIGHT_FIRST_ROW = 3
