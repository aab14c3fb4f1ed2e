"""What every run hands its shell (:class:`Outcome`), and the command line's overrides of a
book's inputs (an error names the option, not a cell)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import DriftsheetError, InputError, option_expected
from ..model.inputs import Inputs
from ..model.simulate import Result
from ..workbook.layout import RunInfo

#: How the command line names the inputs it can override, for its error messages.
OPTIONS = {"points": "--points", "seed": "--seed"}


@dataclass
class Outcome:
    """A run's result; what it wrote (None where no workbook was written, as for a JSON run
    whose only output is JSON: no sheet is built, no picture drawn); the run's time and
    version; and notes after the save (a hard link split off), printed as warnings."""

    result: Result
    plan: Any | None                 # the WritePlan, where a workbook was written
    output: Path | None
    notes: list[str] = field(default_factory=list)
    run: RunInfo | None = None

    def data(self) -> dict:
        """The JSON of the run: ``result.to_dict()`` and the "run" section."""
        d = self.result.to_dict()
        d["run"] = self.run.to_dict()
        return d


def option_problem(e: InputError) -> str:
    return f"option {OPTIONS.get(e.key, e.key)} {e.problem}" + (f"; expected {option_expected(e.expected)}"
                                                                  if e.expected else "")


def with_overrides(inp: Inputs, overrides: dict[str, Any], book: str) -> Inputs:
    """``inp`` with the command line's values; an error names the option, not a cell."""
    if not overrides:
        return inp
    try:
        return inp.replace(**overrides)
    except InputError as e:
        if e.key in overrides:
            raise DriftsheetError(f"{book}: {option_problem(e)}") from None
        raise


def require_site(inp: Inputs, book: str, loc=None) -> None:
    if not inp.has_site:
        where = loc.place("launch_lat_deg") if loc else "input 'launch_lat_deg'"
        raise DriftsheetError(f"{book}: {where} is blank: a map (--kml, --geojson, --basemap) needs the launch site's latitude "
                              f"and longitude in decimal degrees. Nothing was written")
