"""The pages driftsheet draws, each built once a test session and shared by the tests that read
them (tests/outputs/test_pages.py: no text over another; test_type_size.py: no type under 7
pt, from the PDF): the RSO report of every bundled example and of the longest advice, the
launch-window page under three error models, and the limits page of the book and by hour.

The figures stay open for the session (their tests never close them) and each is saved to
PDF once. Every function is cached, so a test asks for a page by name and gets the same one."""
from __future__ import annotations

import io
from functools import lru_cache

from driftsheet import simulate
from driftsheet.model.inputs import Inputs
from driftsheet.outputs.figures import plt
from driftsheet.workbook.reader import read_book_inputs
from helpers import ROOT

SAMPLES = ("paper-example.xlsx", "launch-window.xlsx", "cpr-18000ft-drogue.xlsx", "motor-ejection-3000ft.xlsx")
RUN_AT = "2026-01-01 00:00:00"
#: The passes of a shared report: enough for the map's clouds, the inset and the legend.
POINTS = 2000
LONG_BOOK = "a club's launch day at the far field, second attempt.xlsx"

plt.rcParams["figure.max_open_warning"] = 0     # the session's pages stay open on purpose


def sample_inputs(name: str) -> Inputs:
    path = ROOT / "samples" / name
    return Inputs.from_dict(read_book_inputs(path, path.read_bytes()).values)


@lru_cache(maxsize=None)
def sample_result(name: str):
    """The bundled example ``name`` flown once: POINTS passes, seed 1."""
    return simulate(sample_inputs(name), points=POINTS, seed=1)


@lru_cache(maxsize=None)
def longest_advice_result():
    """The longest advice there is: a surface wind over the limit, advice_rule cautious over
    five error models (an AR(1), the ensemble), failure modes set; and fetched winds with their
    ensemble, the longest wind source. (849 characters: eight lines of the Report sheet.)"""
    from driftsheet.model.inputs import paper_example
    from driftsheet.model.profiles import Ensemble, WindSource
    from driftsheet.model.rules import F214_TABLE
    d = paper_example()
    d.update(range_radius_m=2500.0, correlation_ft=2000.0, error_model="paper", advice_rule="cautious",
             surface_wind_kt=25.0, p_main_fails_pct=2.0, p_drogue_fails_pct=1.0, p_nothing_opens_pct=0.5,
             points=POINTS, seed=1)
    members = tuple(F214_TABLE.convert("ensemble", [[30, 270 + k, 0, 20 + k], [0, 270 + k, 0, 20 + k]])
                    for k in (-6, -2, 2, 6))
    source = WindSource("Open-Meteo forecast", "ukmo_seamless", "2026-12-16T15:00Z", "2026-12-16T14:32:25Z", 4,
                        ensemble_model="ecmwf_ifs025")
    r = simulate(Inputs.from_dict(d), ensemble=Ensemble("ecmwf_ifs025", "2026-12-16T15:00Z", members),
                 wind_source=source)
    assert len(r.decision.risks) == 5 and r.verdict == "no-go" and "surface wind" in r.advice
    return r


@lru_cache(maxsize=None)
def same_descent_result():
    """A motor-ejection flight whose main and nothing-opens modes are one descent, with the
    longest mode name ("Main fails (no drogue: nothing opens) +")."""
    inp = sample_inputs("motor-ejection-3000ft.xlsx").replace(p_main_fails_pct=1.5, p_nothing_opens_pct=0.25)
    r = simulate(inp, points=400, seed=1)
    assert any(o.mode.same_as for o in r.modes)
    return r


RESULTS = {**{s: (lambda s=s: sample_result(s)) for s in SAMPLES}, "longest": longest_advice_result,
           "same descent": same_descent_result}
BOOKS = {"longest": LONG_BOOK, "same descent": "m.xlsx"}


@lru_cache(maxsize=None)
def report(key: str) -> tuple:
    """Both pages of the RSO report of ``key`` (a sample's name, "longest" or "same descent")."""
    from driftsheet.outputs.rso_page import report_figures
    return tuple(report_figures(RESULTS[key](), RUN_AT, BOOKS.get(key, key)))


@lru_cache(maxsize=None)
def window(model: str):
    """The launch-window example's window under ``model`` ("forecast", "paper", or "no-go": a
    300 m range that no hour keeps), 1,000 passes an hour."""
    import shutil
    import tempfile
    from pathlib import Path

    from driftsheet.commands.window import run_window
    from helpers import set_cell
    with tempfile.TemporaryDirectory() as d:
        book = Path(d) / "lw.xlsx"
        shutil.copy(ROOT / "samples" / "launch-window.xlsx", book)
        if model == "no-go":
            set_cell(book, "range_radius_m", 300.0)
        else:
            set_cell(book, "error_model", model)
        return run_window(book, points=1000, seed=1, write=False)


@lru_cache(maxsize=None)
def window_pages(model: str) -> tuple:
    from driftsheet.outputs.window_page import window_figures
    o = window(model)
    return tuple(window_figures(o.window, o.about, "launch-window.xlsx"))


@lru_cache(maxsize=None)
def limits(hours: bool, area: bool = True):
    """The launch-window example's limits (by hour, or of the book's winds), in a 500 m
    launch area or none, 500 passes a trial (doubled until it decides)."""
    from driftsheet.commands.limits import run_limits
    return run_limits(ROOT / "samples" / "launch-window.xlsx", points=500, seed=1,
                      area_radius_m=500.0 if area else None, hours=hours, write=False)


@lru_cache(maxsize=None)
def limits_pages(hours: bool, area: bool = True) -> tuple:
    from driftsheet.outputs.limits_page import limits_figures
    o = limits(hours, area)
    return tuple(limits_figures(o, o.about, "launch-window.xlsx"))


def pdf_of(figs) -> bytes:
    """The pages ``figs`` as one PDF, as the commands save them."""
    from matplotlib.backends.backend_pdf import PdfPages
    buf = io.BytesIO()
    with PdfPages(buf) as pdf:
        for fig in figs:
            pdf.savefig(fig)
    return buf.getvalue()


@lru_cache(maxsize=None)
def pdf(kind: str, *key) -> bytes:
    """The PDF of the pages ``kind`` ("report", "window", "limits") of ``key``."""
    return pdf_of({"report": report, "window": window_pages, "limits": limits_pages}[kind](*key))
