"""driftsheet: where a high-power rocket lands after apogee, by Monte-Carlo descent through
100 ft slices of the atmosphere driven by the Met Office F214 wind forecast.

``Inputs``, ``simulate`` and ``Result`` are imported on first use, so that ``import
driftsheet`` (and the command line's start) stays quick and light."""
__version__ = "0.4.0"

__all__ = ["Inputs", "simulate", "Result", "InputError", "DriftsheetError", "FileProblem", "__version__"]

_LAZY = {"Inputs": ".model.inputs", "simulate": ".model.simulate", "Result": ".model.simulate",
         "InputError": ".errors", "DriftsheetError": ".errors", "FileProblem": ".errors"}


def __getattr__(name: str):
    if name in _LAZY:
        from importlib import import_module
        value = getattr(import_module(_LAZY[name], __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'driftsheet' has no attribute {name!r}")
