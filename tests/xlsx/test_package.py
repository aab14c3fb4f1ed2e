"""The package (driftsheet.xlsx.package): a new book's parts."""


def test_the_bundled_theme_is_the_one_openpyxl_writes():
    """A new book takes Office's default theme from driftsheet's copy (no openpyxl import on
    the way); the copy must stay the text openpyxl itself writes."""
    from openpyxl.writer.theme import theme_xml

    from driftsheet.xlsx.package import THEME
    assert THEME.read_bytes() == theme_xml.encode()
