"""The xlsx file format, knowing nothing of driftsheet: the package's parts, sheet XML, styles,
drawings and charts, defined names, the cell reader and A1 references. What a book of
driftsheet's holds (its sheets, inputs, colours) is :mod:`driftsheet.workbook`'s, passed in."""
