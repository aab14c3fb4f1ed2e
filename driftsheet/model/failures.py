"""Failure modes: where it lands when a parachute does not open (docs/MODEL.md "Failure modes").

Each mode is the same flight, in the same wind and under the same error model, with the
chutes that fail removed: "main fails" is the flight with a main of diameter 0, "drogue
fails" with a drogue of diameter 0, "nothing opens" with both. The body alone then falls at
the Appendix-1 equilibrium speed of body and fins, which the model already computes for a
flight without a drogue. So every mode runs through the mean pass and the randomised passes
that are tested on their own.

Modes that fly the same descent are one mode (a flight without a drogue: "drogue fails" is
the nominal descent, "main fails" is "nothing opens"); their probabilities add.

The combined probability of landing outside (docs/MODEL.md "The combined P(outside)") is the
mixture sum_m p_m P_m; its 95 % interval is the MOVER interval (Zou and Donner 2008) built
from each mode's Wilson interval:
    L = P - sqrt(sum (p_m (P_m - l_m))²),  U = P + sqrt(sum (p_m (u_m - P_m))²),
which is the Wilson interval itself when only the nominal mode has a probability. Under the
ensemble the modes share its members, and the half-widths add linearly instead.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from .inputs import Inputs


@dataclass(frozen=True)
class ModeSpec:
    """One of the four descents: which chutes open in it."""

    key: str
    label: str
    drogue_opens: bool
    main_opens: bool


#: The modes exclude each other: "main only fails" is the flights on which the main fails
#: and the drogue works, "both fail" those on which neither opens (README and docs/launch-day.md:
#: how to turn overall failure rates into these).
MODE_SPECS = (
    ModeSpec("nominal", "Nominal", True, True),
    ModeSpec("main_fails", "Main only fails (drogue works)", True, False),
    ModeSpec("drogue_fails", "Drogue only fails (main works)", False, True),
    ModeSpec("nothing_opens", "Both fail (nothing opens)", False, False),
)
#: A mode's label where the rocket has no drogue to fall back on or to fail.
NO_DROGUE_LABELS = {"main_fails": "Main fails (no drogue: nothing opens)"}
#: Each mode's random stream: the nominal descent keeps the stream of a run without modes.
STREAM = {s.key: i for i, s in enumerate(MODE_SPECS)}
SPEC_OF = {s.key: s for s in MODE_SPECS}
NO_FAILURES = dict(p_main_fails_pct=0.0, p_drogue_fails_pct=0.0, p_nothing_opens_pct=0.0)
#: A failure mode whose chance is blank: shown (where it lands, its energy), never weighted.
NOT_GIVEN = "chance not given"


def mode_inputs(inp: Inputs, key: str) -> Inputs:
    """The ordinary flight that mode ``key`` flies: the failed chutes' diameters set to 0."""
    spec = SPEC_OF[key]
    if key == "nominal":
        return inp
    changes = dict(NO_FAILURES)
    if not spec.drogue_opens:
        changes["drogue_diameter_in"] = 0.0
    if not spec.main_opens:
        changes["main_diameter_in"] = 0.0
    return inp.replace(**changes)


@dataclass(frozen=True)
class Mode:
    """A failure mode of one flight: its chance (0-1, with those of the modes that fly the
    same descent), the inputs it flies, and the modes merged into it."""

    key: str
    label: str
    probability: float
    inputs: Inputs
    same_as: tuple[str, ...] = ()
    given: bool = True          # a chance was typed for it (or one of the modes merged into it)

    @property
    def stream(self) -> int:
        return STREAM[self.key]

    @property
    def chance(self) -> str:
        """The chance of this descent as typed, in words: "a chance of 0.04 %", or "chance not
        given" where its cell is blank (blank is not 0)."""
        return f"a chance of {self.probability * 100:.6g} %" if self.given else NOT_GIVEN

    @property
    def chance_short(self) -> str:
        """The chance in a table's cell: "0.04 %", or "not given"."""
        return f"{self.probability * 100:.6g} %" if self.given else "not given"

    def describe(self) -> str:
        """The mode in words: its label, and the modes that are the same descent for this
        rocket."""
        if not self.same_as or self.key in NO_DROGUE_LABELS and self.label == NO_DROGUE_LABELS[self.key]:
            return self.label
        others = " and ".join(SPEC_OF[k].label.split(" (")[0].lower() for k in self.same_as)
        return f"{self.label}; for this rocket the same descent as {others}"


def mode_probabilities(inp: Inputs) -> dict[str, float]:
    """The chance (0-1) typed for each of the four modes; the nominal descent has the rest."""
    fails = inp.failure_probabilities
    return {"nominal": max(0.0, 1.0 - sum(fails.values())), **fails}


def failure_modes(inp: Inputs) -> list[Mode]:
    """The distinct descents of ``inp``, nominal first, each with its probability."""
    probs = mode_probabilities(inp)
    given = {"nominal": True, **inp.failure_given}
    found: dict[tuple[bool, bool], Mode] = {}
    drogue = inp.drogue_diameter_in > 0
    for spec in MODE_SPECS:
        chutes = (spec.drogue_opens and drogue, spec.main_opens and inp.main_diameter_in > 0)
        if chutes in found:
            m = found[chutes]
            found[chutes] = Mode(m.key, m.label, m.probability + probs[spec.key], m.inputs, m.same_as + (spec.key,),
                                 m.given or given[spec.key])
        else:
            label = spec.label if drogue else NO_DROGUE_LABELS.get(spec.key, spec.label)
            found[chutes] = Mode(spec.key, label, probs[spec.key], mode_inputs(inp, spec.key), given=given[spec.key])
    return list(found.values())


def left_out(modes: Sequence[Mode]) -> list[str]:
    """The descents whose chance is not given, in a few words each ("main fails", "both fail"):
    shown, and left out of the combined P(outside)."""
    return [m.label.split(" (")[0].lower() for m in modes if not m.given]


def left_out_words(modes: Sequence[Mode]) -> str:
    """What the combined P(outside) leaves out, in words: "" where every chance is given."""
    out = left_out(modes)
    return f"{' and '.join(out)} left out: {'its' if len(out) == 1 else 'their'} chance not given" if out else ""


def any_failure(inp: Inputs) -> bool:
    """Has the user given any failure mode a probability?"""
    return any(p > 0 for p in inp.failure_probabilities.values())


def mixture_interval(terms: Sequence[tuple[float, float, float, float]],
                     shared: bool = False) -> tuple[float, float, float]:
    """P = sum w P_m and its MOVER 95 % interval from ``terms`` of (weight w, P_m, low, high).

    The modes' estimates are independent (each mode flies its own stream), so their
    half-widths add in quadrature; ``shared``: their intervals come from one shared source
    (the ensemble's members, the same for every mode), so they add linearly, the MOVER
    bound for fully dependent estimates, and a combined interval is never narrower than the
    members allow."""
    p = sum(w * pm for w, pm, _, _ in terms)
    if shared:
        down = sum(w * (pm - lo) for w, pm, lo, _ in terms)
        up = sum(w * (hi - pm) for w, pm, _, hi in terms)
    else:
        down = math.sqrt(sum((w * (pm - lo)) ** 2 for w, pm, lo, _ in terms))
        up = math.sqrt(sum((w * (hi - pm)) ** 2 for w, pm, _, hi in terms))
    return p, max(0.0, p - down), min(1.0, p + up)
