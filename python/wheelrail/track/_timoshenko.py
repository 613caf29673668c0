"""The two-node Timoshenko beam element with interdependent interpolation.

Friedman & Kosmatka, "An improved two-node Timoshenko beam finite element", Computers &
Structures 47(3), 473-481, 1993: cubic deflection and quadratic rotation fields that solve the
static Timoshenko equations (their eq. 13), the stiffness matrix (eq. 17, exact statically) and
the consistent mass (the exact integral of those shape functions, eq. 19-21).  Used by the rail
on discrete sleepers (:mod:`wheelrail.track.discrete`) and its state-space modes
(:mod:`wheelrail.track.statespace`), which evaluate the rail displacement at a running point with
the
same shape functions.

Examples
--------
The deflection shape functions interpolate the nodal values (1 at their own node's w, 0 at
the other's) and, with ``phi = 0``, reduce to the Hermite cubics:

>>> import numpy as np
>>> nw, nt = shape_functions(np.array([0.0, 0.5, 1.0]), 2.0, 0.0)
>>> (nw.round(3) + 0.0).tolist()
[[1.0, 0.0, 0.0, 0.0], [0.5, 0.25, 0.5, -0.25], [0.0, 0.0, 1.0, 0.0]]
"""

from __future__ import annotations

import numpy as np

#: Gauss-Legendre points for the consistent mass integral (the integrand is a polynomial of
#: degree 6 in the element coordinate, integrated exactly by 4 points).
_GAUSS = np.polynomial.legendre.leggauss(4)


def shape_functions(xi: np.ndarray, le: float, phi: float) -> tuple[np.ndarray, np.ndarray]:
    """Interdependent shape functions at ``xi = x / le`` in [0, 1] (F&K 1993, eq. 13).

    Returns ``(N_w, N_theta)``, each of shape ``(len(xi), 4)``, for the element DOFs
    ``[w1, theta1, w2, theta2]`` with ``theta`` the rotation of the cross-section (``= dw/dx``
    without shear).  ``phi = 12 EI / (kappa G A le^2)`` is the shear parameter.
    """
    xi = np.asarray(xi, dtype=float)
    c = 1.0 / (1.0 + phi)
    x2, x3 = xi * xi, xi * xi * xi
    nw = np.stack(
        [
            c * (2.0 * x3 - 3.0 * x2 - phi * xi + 1.0 + phi),
            c * le * (x3 - (2.0 + 0.5 * phi) * x2 + (1.0 + 0.5 * phi) * xi),
            -c * (2.0 * x3 - 3.0 * x2 - phi * xi),
            c * le * (x3 - (1.0 - 0.5 * phi) * x2 - 0.5 * phi * xi),
        ],
        axis=-1,
    )
    nt = np.stack(
        [
            6.0 * c / le * (x2 - xi),
            c * (3.0 * x2 - (4.0 + phi) * xi + 1.0 + phi),
            -6.0 * c / le * (x2 - xi),
            c * (3.0 * x2 - (2.0 - phi) * xi),
        ],
        axis=-1,
    )
    return nw, nt


def element_stiffness(le: float, EI: float, kGA: float) -> np.ndarray:
    """Element stiffness matrix (F&K 1993, eq. 17); exact for a statically loaded beam."""
    phi = 12.0 * EI / (kGA * le * le)
    L = le
    return (EI / ((1.0 + phi) * L**3)) * np.array(
        [
            [12.0, 6.0 * L, -12.0, 6.0 * L],
            [6.0 * L, (4.0 + phi) * L * L, -6.0 * L, (2.0 - phi) * L * L],
            [-12.0, -6.0 * L, 12.0, -6.0 * L],
            [6.0 * L, (2.0 - phi) * L * L, -6.0 * L, (4.0 + phi) * L * L],
        ]
    )


def element_mass(le: float, rhoA: float, rhoI: float, phi: float) -> np.ndarray:
    """Consistent mass: ``int rho A N_w^T N_w + rho I N_theta^T N_theta dx`` (F&K 1993, eq. 19-21).

    Integrated by 4-point Gauss-Legendre quadrature, exact for these degree-6 polynomials, so it
    is the closed form of F&K's eq. 20-21 (checked in ``tests/track/test_discrete.py``).
    """
    t, wts = _GAUSS
    xi = 0.5 * (t + 1.0)
    nw, nt = shape_functions(xi, le, phi)
    wq = 0.5 * le * wts
    return rhoA * (nw.T * wq) @ nw + rhoI * (nt.T * wq) @ nt


def point_flexibility(xi: float, le: float, EI: float, kGA: float) -> float:
    """Deflection per unit load at ``xi`` of the element clamped at both nodes, m/N.

    The element's shape functions are exact homogeneous static solutions, so the exact static
    deflection of a beam of these elements under a point load inside element ``e`` is the
    interpolated nodal solution (consistent load vector ``N(xi)``) plus the deflection of
    element ``e`` alone, clamped at its nodes, under the same load (Tong, "Exact solution of
    certain problems by finite-element method", AIAA J. 7, 1969): this function.  It is zero
    at the nodes.  Computed exactly by splitting the element at the load into two elements of
    lengths ``a = xi le`` and ``b = le - a`` (exact under nodal loads) clamped at the far ends:
    the inverse of the load node's 2 x 2 stiffness, its (w, w) entry.  The shear part,
    ``a b / (kGA le)``, dominates for Table 1's kappa = 0.4 rail; without it the receptance
    between nodes is 0.55 % (12 elements per bay) to 0.85 % (8) too stiff at mid-element.

    Examples
    --------
    The Euler-Bernoulli limit (kGA -> oo) is ``a^3 b^3 / (3 EI le^3)``; mid-element ``le^3 /
    (192 EI)``:

    >>> g = point_flexibility(0.5, 2.0, 1.0, 1e12)
    >>> round(g * 192 / 8, 6)
    1.0
    """
    if xi <= 1e-12 or xi >= 1.0 - 1e-12:
        return 0.0
    a, b = xi * le, (1.0 - xi) * le
    ka = element_stiffness(a, EI, kGA)[2:, 2:]  # the load node is node 2 of the left part
    kb = element_stiffness(b, EI, kGA)[:2, :2]  # and node 1 of the right part
    s = ka + kb
    return float(s[1, 1] / (s[0, 0] * s[1, 1] - s[0, 1] * s[1, 0]))
