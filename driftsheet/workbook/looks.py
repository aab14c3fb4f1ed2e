"""driftsheet's cell styles: the look of each tag a sheet's cells name (title, header, unit,
label, value, input, warning, note, fact) and of the Report sheet's verdict banner, in its
colours (:data:`driftsheet.outputs.style.VERDICT_COLOURS`). :class:`~driftsheet.xlsx.styles.Styles`
adds them to a book's stylesheet."""
from __future__ import annotations

from ..outputs.style import VERDICT_COLOURS
from ..xlsx.styles import Look

LOOKS = {
    "title": Look(bold=True, size=14, colour="1F3864"),
    "header": Look(bold=True, fill="D9E1F2"),
    "unit": Look(italic=True, colour="595959"),
    "label": Look(),
    "value": Look(border=True),
    "input": Look(bold=True, colour="1F3864", fill="FFF2CC", border=True),
    "warning": Look(bold=True, colour="C00000"),
    "note": Look(italic=True, colour="595959"),
    "fact": Look(bold=True, colour="1F3864"),
}
# the verdict banner of the Report sheet: its background and text colours, the headline bold
for _key, (_bg, _fg) in VERDICT_COLOURS.items():
    _name = f"verdict_{_key or 'none'}"
    LOOKS[_name] = Look(colour=_fg, fill=_bg)
    LOOKS[_name + "_head"] = Look(bold=True, size=13, colour=_fg, fill=_bg)
