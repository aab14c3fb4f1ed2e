"""The commands: one module per command (its arguments, its orchestration and its console
text), and the pieces they share (a hold on a book, the outcome of a run, the console).

This is the imperative shell above the workbook, the Excel files and the model; nothing
below it imports it (import-linter, pyproject.toml). :mod:`driftsheet.cli` dispatches to it."""
