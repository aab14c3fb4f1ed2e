"""The commands: one module per command (its arguments, its orchestration and its console
text), and the pieces they share (a hold on a book, the outcome of a run, the console).

This is the imperative shell above the workbook, the Excel files and the model; nothing
below it imports it (import-linter, pyproject.toml). :mod:`driftsheet.cli` dispatches to it."""

#: The subcommands, in the order ``driftsheet --help`` lists them, each with the module of this
#: package that holds it (``driftsheet BOOK`` itself is :mod:`driftsheet.commands.run`).
SUBCOMMANDS = {"new": "new", "import": "import_design", "wind": "wind", "window": "window", "limits": "limits",
               "flight": "flight", "verify": "verify", "calibrate": "calibrate", "macros": "macros",
               "ascent": "ascent", "tilt": "tilt"}
