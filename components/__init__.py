"""Physical blocks of the curve-squeal model (Huang 2007), defined once.

numpy/scipy only: no FMI here. The FMUs in ``fmus/`` wrap these blocks and the frequency-domain
module in ``cosim/`` uses them directly.

Sub-modules:
    wheel      modal wheel (Eqs 5.1-5.6, Appendix J)
    rail       rail from the equivalent systems of Table L-1 (Eqs 5.7-5.20, Appendix M)
    modal      generic modal structure (used by the wheel and the twin-disc rail disc)
    transform  rigid transformation to another contact position and angle (Eqs 5.21-5.26)
    contact    Hertz, Kalker coefficients, FASTSIM, falling friction, Shen-Hedrick-Elkins
    errors     the project's input error (file, field, message)
    cache      the per-user cache folder (built FMUs, numba's compiled kernels)
"""

from pathlib import Path

from components.cache import configure_numba

configure_numba()       # numba's cache in the user's cache folder, set before any kernel is compiled or loaded

DATA_DIR = Path(__file__).resolve().parent / "data"
