"""Native Excel charts and pictures: DrawingML chart parts, the drawing that anchors them
on a sheet, and anchors found and replaced inside a drawing that belongs to the user.

Every chart is an XY scatter with ``<c:scatterStyle>`` (the schema requires it), its series
referring to cells by sheet and column; the lines' width and the markers' sizes are the
caller's. Each anchor carries the name the caller gives it, which is how a rerun finds its
own (:func:`anchor_name`).
"""
from __future__ import annotations

import re
import struct

from typing import Mapping

from . import a1
from .described import ChartLike, SeriesLike
from .xmltext import NS, XML_DECL, esc, found, num

EMU_PER_CM = 360_000
EMU_PER_PX = 9525            # at 96 dpi
EMU_PER_PT = 12_700
CHART_URI = "http://schemas.openxmlformats.org/drawingml/2006/chart"
_DECLS = (f'xmlns:xdr="{NS["xdr"]}" xmlns:a="{NS["a"]}" xmlns:r="{NS["r"]}" xmlns:c="{NS["c"]}"')


def _rich(text: str, size: int, bold: bool, rot: int | None = None) -> str:
    body = f'<a:bodyPr rot="{rot}" vert="horz"/>' if rot is not None else "<a:bodyPr/>"
    b = ' b="1"' if bold else ' b="0"'
    return (f'<c:tx><c:rich>{body}<a:lstStyle/><a:p><a:pPr><a:defRPr sz="{size}"{b}/></a:pPr><a:r>'
            f'<a:rPr lang="en-GB" sz="{size}"{b}/><a:t>{esc(text, quote=False)}</a:t></a:r></a:p></c:rich></c:tx>')


def _title(text: str, size: int = 1200, bold: bool = True, rot: int | None = None) -> str:
    return f'<c:title>{_rich(text, size, bold, rot)}<c:overlay val="0"/></c:title>'


def _colour(rgb: str) -> str:
    return f'<a:solidFill><a:srgbClr val="{rgb}"/></a:solidFill>'


def _series(i: int, s: SeriesLike, marker_size: Mapping[str, int], line_width_pt: float) -> str:
    ref = lambda col: a1.qualified(s.sheet, f"{a1.ref(s.first_row, col)}:{a1.ref(s.last_row, col)}")
    if s.style in ("line", "held"):   # held: the wind held beyond the data, dashed
        dash = '<a:prstDash val="dash"/>' if s.style == "held" else ""
        sp = f'<c:spPr><a:ln w="{int(line_width_pt * EMU_PER_PT)}">{_colour(s.colour)}{dash}</a:ln></c:spPr>'
        marker = '<c:marker><c:symbol val="none"/></c:marker>'
    else:
        sp = '<c:spPr><a:ln><a:noFill/></a:ln></c:spPr>'
        symbol = "circle" if s.style == "markers" else "diamond"
        # a landing is a small dot with no outline (an outline made it a square that buried the
        # ellipses); one marker is outlined in its colour
        line = "<a:ln><a:noFill/></a:ln>" if s.style == "markers" else f"<a:ln>{_colour(s.colour)}</a:ln>"
        marker = (f'<c:marker><c:symbol val="{symbol}"/><c:size val="{marker_size[s.style]}"/>'
                  f'<c:spPr>{_colour(s.colour)}{line}</c:spPr></c:marker>')
    return (f'<c:ser><c:idx val="{i}"/><c:order val="{i}"/><c:tx><c:v>{esc(s.title, quote=False)}</c:v></c:tx>{sp}'
            f'{marker}<c:xVal><c:numRef><c:f>{esc(ref(s.x_col), quote=False)}</c:f></c:numRef></c:xVal>'
            f'<c:yVal><c:numRef><c:f>{esc(ref(s.y_col), quote=False)}</c:f></c:numRef></c:yVal>'
            f'<c:smooth val="0"/></c:ser>')


def _text_props(size_pt: float) -> str:
    """The type size of an axis's tick labels or a legend (``<c:txPr>``)."""
    return (f'<c:txPr><a:bodyPr/><a:lstStyle/><a:p><a:pPr><a:defRPr sz="{round(size_pt * 100)}"/></a:pPr>'
            '<a:endParaRPr lang="en-GB"/></a:p></c:txPr>')


def _axis(ax_id: int, cross: int, pos: str, title: str, lim, fmt: str = "#,##0", major: float | None = None,
          text_pt: float = 10.0, log: bool = False) -> str:
    scaling = ('<c:logBase val="10"/>' if log else "") + '<c:orientation val="minMax"/>'
    if lim:
        scaling += f'<c:max val="{num(lim[1])}"/><c:min val="{num(lim[0])}"/>'
    return (f'<c:valAx><c:axId val="{ax_id}"/><c:scaling>{scaling}</c:scaling><c:delete val="0"/>'
            f'<c:axPos val="{pos}"/><c:majorGridlines><c:spPr><a:ln w="3175"><a:solidFill><a:srgbClr val="D9D9D9"/>'
            f'</a:solidFill></a:ln></c:spPr></c:majorGridlines>'
            f'{_title(title, round(text_pt * 100), False, -5400000 if pos == "l" else None)}'
            f'<c:numFmt formatCode="{esc(fmt)}" sourceLinked="0"/><c:majorTickMark val="out"/>'
            f'<c:minorTickMark val="none"/><c:tickLblPos val="low"/>{_text_props(text_pt)}<c:crossAx val="{cross}"/>'
            f'<c:crosses val="autoZero"/><c:crossBetween val="midCat"/>'
            + (f'<c:majorUnit val="{num(major)}"/>' if major else "") + '</c:valAx>')


#: The share of a chart the axis titles, tick labels and the title take (left, top, and the
#: legend's side), as fractions of its width and height.
PLOT_MARGINS = dict(left=0.12, top=0.1, legend_r=0.36, legend_b=0.3, bottom=0.12)


def _plot_layout(chart: ChartLike) -> str:
    """The plot area's layout: automatic, or for a ``square`` chart placed by hand, as tall as
    it is wide (an equal scale on both axes, when their spans are equal)."""
    if not chart.square:
        return "<c:layout/>"
    w_cm, h_cm = chart.size_cm
    m = PLOT_MARGINS
    room_w = w_cm * (1 - m["left"] - (m["legend_r"] if chart.legend == "r" else 0.04))
    room_h = h_cm * (1 - m["top"] - (m["legend_b"] if chart.legend == "b" else m["bottom"]))
    side = min(room_w, room_h)
    return ('<c:layout><c:manualLayout><c:layoutTarget val="inner"/><c:xMode val="edge"/><c:yMode val="edge"/>'
            f'<c:x val="{m["left"]:.4f}"/><c:y val="{m["top"]:.4f}"/><c:w val="{side / w_cm:.4f}"/>'
            f'<c:h val="{side / h_cm:.4f}"/></c:manualLayout></c:layout>')


def chart_xml(chart: ChartLike, marker_size: Mapping[str, int], line_width_pt: float) -> bytes:
    """The chart part of ``chart`` (a :class:`~driftsheet.workbook.cells.Chart`, say): its
    series' lines ``line_width_pt`` wide, a marker of style s ``marker_size[s]`` points."""
    series = "".join(_series(i, s, marker_size, line_width_pt) for i, s in enumerate(chart.series))
    return (XML_DECL.decode() +
            f'<c:chartSpace xmlns:c="{NS["c"]}" xmlns:a="{NS["a"]}" xmlns:r="{NS["r"]}">'
            '<c:roundedCorners val="0"/><c:chart>' + _title(chart.title, round((chart.text_pt + 2) * 100))
            + '<c:autoTitleDeleted val="0"/>'
            f'<c:plotArea>{_plot_layout(chart)}<c:scatterChart><c:scatterStyle val="lineMarker"/><c:varyColors val="0"/>'
            f'{series}<c:axId val="500100"/><c:axId val="500200"/></c:scatterChart>'
            + _axis(500100, 500200, "b", chart.x_title, chart.x_lim, chart.x_format, chart.x_major, chart.text_pt)
            + _axis(500200, 500100, "l", chart.y_title, chart.y_lim, chart.y_format, chart.y_major, chart.text_pt,
                    chart.y_log)
            + f'</c:plotArea><c:legend><c:legendPos val="{chart.legend}"/>'
            + "".join(f'<c:legendEntry><c:idx val="{i}"/><c:delete val="1"/></c:legendEntry>'
                      for i in chart.hidden_legend)
            + '<c:overlay val="0"/>'
            f'{_text_props(chart.text_pt)}</c:legend>'
            '<c:plotVisOnly val="1"/><c:dispBlanksAs val="gap"/></c:chart></c:chartSpace>').encode()


def _from(anchor: str) -> str:
    r, c = a1.rc(anchor)
    return (f"<xdr:from><xdr:col>{c - 1}</xdr:col><xdr:colOff>0</xdr:colOff><xdr:row>{r - 1}</xdr:row>"
            f"<xdr:rowOff>0</xdr:rowOff></xdr:from>")


def chart_anchor(anchor: str, size_cm, rid: str, shape_id: int, name: str, declare: bool = False) -> str:
    cx, cy = (int(v * EMU_PER_CM) for v in size_cm)
    decl = f" {_DECLS}" if declare else ""
    return (f"<xdr:oneCellAnchor{decl}>{_from(anchor)}<xdr:ext cx=\"{cx}\" cy=\"{cy}\"/>"
            f'<xdr:graphicFrame macro=""><xdr:nvGraphicFramePr><xdr:cNvPr id="{shape_id}" '
            f'name="{esc(name)}"/><xdr:cNvGraphicFramePr/></xdr:nvGraphicFramePr>'
            '<xdr:xfrm><a:off x="0" y="0"/><a:ext cx="0" cy="0"/></xdr:xfrm><a:graphic>'
            f'<a:graphicData uri="{CHART_URI}"><c:chart r:id="{rid}"/></a:graphicData></a:graphic>'
            "</xdr:graphicFrame><xdr:clientData/></xdr:oneCellAnchor>")


def png_size(png: bytes) -> tuple[int, int]:
    """Width and height (px) of a PNG."""
    if png[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    return struct.unpack(">II", png[16:24])


def picture_anchor(anchor: str, png: bytes, rid: str, shape_id: int, name: str) -> str:
    w, h = png_size(png)
    cx, cy = w * EMU_PER_PX, h * EMU_PER_PX
    return (f"<xdr:oneCellAnchor>{_from(anchor)}<xdr:ext cx=\"{cx}\" cy=\"{cy}\"/><xdr:pic><xdr:nvPicPr>"
            f'<xdr:cNvPr id="{shape_id}" name="{esc(name)}"/><xdr:cNvPicPr><a:picLocks noChangeAspect="1"/>'
            f'</xdr:cNvPicPr></xdr:nvPicPr><xdr:blipFill><a:blip r:embed="{rid}"/><a:stretch><a:fillRect/></a:stretch>'
            f'</xdr:blipFill><xdr:spPr><a:xfrm><a:off x="0" y="0"/><a:ext cx="{cx}" cy="{cy}"/></a:xfrm>'
            '<a:prstGeom prst="rect"><a:avLst/></a:prstGeom></xdr:spPr></xdr:pic><xdr:clientData/></xdr:oneCellAnchor>')


def drawing_xml(anchors: list[str]) -> bytes:
    return (XML_DECL.decode() + f"<xdr:wsDr {_DECLS}>" + "".join(anchors) + "</xdr:wsDr>").encode()


# ---------------------------------------------------------------------- a user's drawing
_ANCHOR = re.compile(rb"<((?:[\w.-]+:)?)(twoCellAnchor|oneCellAnchor|absoluteAnchor)\b.*?</\1\2>", re.S)


def anchors(xml: bytes) -> list[re.Match]:
    return list(_ANCHOR.finditer(xml))


def anchor_name(anchor: bytes) -> str:
    m = re.search(rb'<(?:[\w.-]+:)?cNvPr\b[^>]*\bname="([^"]*)"', anchor)
    return m.group(1).decode() if m else ""


def anchor_rids(anchor: bytes) -> list[str]:
    """The relationship ids an anchor uses (its chart or picture)."""
    return [m.decode() for m in re.findall(rb'\b(?:[\w.-]+:)?(?:id|embed)="(rId[^"]*)"', anchor)]


def replace_anchors(xml: bytes, remove: list[re.Match], add: list[str]) -> bytes:
    """A user's drawing with the ``remove`` anchors taken out and ``add`` put at the end."""
    out, pos = [], 0
    for m in remove:
        out.append(xml[pos:m.start()])
        pos = m.end()
    out.append(xml[pos:])
    xml = b"".join(out)
    close = found(re.search(rb"</(?:[\w.-]+:)?wsDr>\s*$", xml), "</wsDr>")
    return xml[:close.start()] + "".join(add).encode() + xml[close.start():]
