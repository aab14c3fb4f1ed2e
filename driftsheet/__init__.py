"""driftsheet: where a high-power rocket lands after apogee, by Monte-Carlo descent through
100 ft slices of the atmosphere driven by the Met Office F214 wind forecast."""
from .errors import DriftsheetError, FileProblem, InputError
from .inputs import Inputs
from .model import Result, simulate

__version__ = "0.1.0"
__all__ = ["Inputs", "simulate", "Result", "InputError", "DriftsheetError", "FileProblem", "__version__"]
