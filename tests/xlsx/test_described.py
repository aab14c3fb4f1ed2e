"""driftsheet's own records (driftsheet.workbook.cells, layout.PrintSetup) have every attribute
the xlsx writer reads of a sheet (driftsheet.xlsx.described's protocols, which mypy holds the
writer to): a member missing on either side fails here, not on a run."""
import numpy as np
import pytest

from driftsheet.workbook import cells, layout
from driftsheet.xlsx import described


def _members(protocol) -> set[str]:
    return {n for n in vars(protocol) if not n.startswith("_")}


TABLE = cells.Table(1, 1, ["a"], ["m"], [np.array([1.0])], ["0.0"])
SERIES = cells.series_of("s", "S", TABLE, 0, 0, 1, "line", "000000")
RECORDS = [(described.CellLike, cells.Cell(1, 1, 2.0)), (described.TableLike, TABLE),
           (described.SeriesLike, SERIES), (described.ChartLike, cells.Chart("S", "A1", "t", "x", "y", [SERIES])),
           (described.ValidationLike, cells.CellValidation("A1", "decimal", None, "0", None, "t", "e")),
           (described.PrintSetupLike, layout.PrintSetup()),
           (described.SheetLike, cells.Sheet("S", [cells.Cell(1, 1, 2.0)], [TABLE]))]


@pytest.mark.parametrize("protocol, record", RECORDS, ids=[p.__name__ for p, _ in RECORDS])
def test_each_record_has_what_the_writer_reads(protocol, record):
    members = _members(protocol)
    assert len(members) >= 6
    assert not [m for m in members if not hasattr(record, m)]
