"""The inputs a result was made from, as the record keeps them: the Results area of a run, a
launch window, the limits. A later command on inputs edited since (in Excel, say) compares
them, and marks what is of other inputs stale (:mod:`driftsheet.workbook.stale`)."""
from __future__ import annotations

import hashlib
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


def flights_flown(flights) -> str:
    """The recorded flights a Calibration or Verification sheet was made from, for the record:
    each flight's name and 8 hex digits of its inputs and observed landing, a line each
    ("S01:1a2b3c4d"), short enough for one cell however many flights."""
    def one(f) -> str:
        text = json.dumps([flown_inputs(f.inputs), round(float(f.observed_east_m), 3),
                           round(float(f.observed_north_m), 3)], ensure_ascii=False)
        return f"{f.name}:{hashlib.sha1(text.encode('utf-8')).hexdigest()[:8]}"
    return "\n".join(one(f) for f in flights)


def changed_flights(recorded: str, now: str) -> list[str]:
    """The flights, by name, that differ between two :func:`flights_flown` texts: changed,
    added or left out."""
    def parse(text):
        return dict(item.rsplit(":", 1) for item in text.splitlines() if ":" in item)
    then, today = parse(recorded), parse(now)
    return sorted(n for n in set(then) | set(today) if then.get(n) != today.get(n))
