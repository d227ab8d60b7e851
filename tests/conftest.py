import math
import os
import sys
from pathlib import Path

import pytest
from flapwing.modal.definition.wing import baseline
from scipy.integrate import quad
from scipy.optimize import brentq

sys.path.insert(0, str(Path(__file__).parent))  # shared test data modules (bad_inputs)
os.environ.setdefault("MPLBACKEND", "Agg")  # figures are written, never shown


@pytest.fixture(scope="session")
def paper_wing():
    """Table 2 baseline: N_w = 2, N_gamma = 1."""
    return baseline()


@pytest.fixture(scope="session")
def southwell_coefficient():
    """P11/C11 of the uniform cantilever's first mode, by scipy.quad of the textbook form.

    chi = cosh bx - cos bx - k (sinh bx - sin bx), k = (cosh b + cos b)/(sinh b + sin b), b the
    first root of 1 + cos b cosh b = 0; P11 = int S_x chi'^2 with S_x = (1 - x^2)/2 (Eq. 14,
    uniform m = R = 1) and C11 = int chi^2. Independent of flapwing.modal.beam.modes (its stable
    form) and of its Gauss-Legendre rule; quad's error estimates are ~1e-14
    (docs/derivations/model.md, 3: 1.193336).
    """
    beta = brentq(lambda b: 1.0 + math.cos(b) * math.cosh(b), 1.0, 3.0, xtol=1e-15)
    k = (math.cosh(beta) + math.cos(beta)) / (math.sinh(beta) + math.sin(beta))

    def shape(x):
        return (
            math.cosh(beta * x)
            - math.cos(beta * x)
            - k * (math.sinh(beta * x) - math.sin(beta * x))
        )

    def slope(x):
        return beta * (
            math.sinh(beta * x)
            + math.sin(beta * x)
            - k * (math.cosh(beta * x) - math.cos(beta * x))
        )

    tension = quad(lambda x: 0.5 * (1.0 - x * x) * slope(x) ** 2, 0.0, 1.0, epsabs=1e-13)[0]
    modal_mass = quad(lambda x: shape(x) ** 2, 0.0, 1.0, epsabs=1e-13)[0]
    return tension / modal_mass
