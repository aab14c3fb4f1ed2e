"""Worksheet XML (driftsheet.xlsx.sheetxml): a table's numbers written to the digits they hold,
whatever their format shows."""
import re

import numpy as np


def test_a_tables_numbers_keep_their_digits_whatever_the_format_shows():
    # "#,##0" shows 631 but the cell holds 630.63; a date keeps its seconds; whole numbers stay whole
    from driftsheet.workbook.cells import Sheet, Table
    from driftsheet.xlsx.sheetxml import worksheet_xml
    t = Table(1, 1, ["a", "b", "c"], ["", "", ""],
              [np.array([630.629077244336, 1.5]), np.array([46371.5, 46371.541666666664]), np.array([3, 4])],
              ["#,##0", "yyyy-mm-dd hh:mm", "0"])
    xml = b"".join(worksheet_xml(Sheet("s", tables=[t]), lambda tag, fmt, align=None: 0)).decode()
    values = re.findall(r"<v>([^<]*)</v>", xml)
    assert values[:6] == ["630.6290772", "46371.5", "3", "1.5", "46371.5416666667", "4"]
