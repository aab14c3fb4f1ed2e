"""The inputs a result was made from, as the record keeps them: the Results area of a run, a
launch window, the limits. A later command on inputs edited since (in Excel, say) compares
them, and marks what is of other inputs stale (:mod:`driftsheet.workbook.stale`)."""
from __future__ import annotations

import json

#: Inputs a run sets for itself (the command line's passes and seed), left out of what a
#: sheet records it was made from.
RUN_KEYS = ("points", "seed")
#: What a launch window, or limits by hour, take from each stored hour instead of the book:
#: its F214 rows and its own forecast surface wind.
HOURLY_KEYS = ("f214_input", "surface_wind_kt", "surface_wind_from_deg")


def flown_inputs(inp, leave_out: tuple[str, ...] = ()) -> str:
    """The inputs a sheet is made from, as canonical JSON for the record (``inp``: the
    model's Inputs), without the run's own keys and those in ``leave_out``."""
    d = {k: v for k, v in inp.to_dict().items() if k not in RUN_KEYS + tuple(leave_out)}
    return json.dumps(d, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
