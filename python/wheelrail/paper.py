"""The paper's published data, exactly as printed.

T.X. Wu and D.J. Thompson, "Wheel/rail non-linear interaction with coupling between vertical and
lateral directions", ISVR, August 2002.

* :data:`TABLE1` -- the track parameters of Table 1 (SI units, as printed).
* :data:`TABLE2` -- the equivalent track models of Table 2: for each receptance the numerator
  coefficients ``b`` (highest power first, b_1 ... b_n) and the monic denominator coefficients
  ``a`` (a_1 ... a_n, the leading 1 omitted as in the paper), eq. (1).
* :data:`WHEEL`, :data:`CONTACT`, :data:`CASES` -- the section 4-5 values.

Nothing here is rounded or refitted: five significant digits, as printed.  (Those five digits
matter: near the torsional pole-zero pair at 3.65 kHz they move the response by several dB.)

Examples
--------
>>> from wheelrail.paper import CASES, SPEED, TABLE2
>>> round(SPEED * 3.6, 9), len(CASES)   # 140 km/h; Figures 8, 9, 10, 12
(140.0, 4)
>>> [len(TABLE2[k]["a"]) for k in ("vertical", "lateral", "cross", "torsional")]
[4, 8, 10, 14]
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = ["TABLE1", "TABLE2", "WHEEL", "CONTACT", "CASES", "SPEED", "SETTLE"]

#: Table 1, "Track parameters".  The second row printed as ``I_fp`` (0.40e-6 m^4) is the foot's
#: torsion constant; it is stored here as ``J_f``.
TABLE1 = MappingProxyType(
    {
        "E": 2.1e11,  # Young's modulus of rail, N/m^2
        "G": 0.77e11,  # shear modulus of rail, N/m^2
        "rho": 7850.0,  # density of rail, kg/m^3
        "eta_r": 0.01,  # loss factor of rail
        "A": 7.65e-3,  # cross-sectional area of rail (vertical vibration), m^2
        "I": 30.6e-6,  # area moment of inertia, m^4
        "kappa": 0.4,  # shear coefficient (vertical)
        "A_h": 2.85e-3,  # cross-sectional area of rail head (lateral vibration), m^2
        "I_h": 1.26e-6,  # head area moment of inertia, m^4
        "I_hp": 1.63e-6,  # head polar moment of inertia, m^4
        "J_h": 1.03e-6,  # head torsional moment of inertia, m^4
        "A_f": 2.63e-3,  # cross-sectional area of rail foot, m^2
        "I_f": 4.92e-6,  # foot area moment of inertia, m^4
        "I_fp": 4.99e-6,  # foot polar moment of inertia, m^4
        "J_f": 0.40e-6,  # foot torsional moment of inertia (printed as a second "I_fp"), m^4
        "A_w": 2.17e-3,  # cross-sectional area of rail web, m^2
        "I_w": 0.63e-6,  # web area moment of inertia, m^4 (per unit rail length: t_w^3/12)
        "kappa_l": 0.85,  # shear coefficient (lateral)
        "k_pv": 583e6,  # pad vertical stiffness, N/m^2
        "k_pl": 83e6,  # pad lateral stiffness, N/m^2
        "k_pr": 1.09e6,  # pad rotational stiffness, N/m (N m/rad per m)
        "eta_p": 0.25,  # pad loss factor
        "m_s": 270.0,  # sleeper mass, kg/m
        "k_bv": 83e6,  # ballast vertical stiffness, N/m^2
        "k_bl": 133e6,  # ballast lateral stiffness, N/m^2
        "eta_b": 1.0,  # ballast loss factor
    }
)


def _tf(b: tuple[float, ...], a: tuple[float, ...]) -> MappingProxyType:
    assert len(b) == len(a)  # deg B = deg A - 1 for every Table 2 model
    return MappingProxyType({"b": b, "a": a})


#: Table 2, "Parameters of the equivalent track models", eq. (1):
#: H(s) = (b_1 s^(n-1) + ... + b_n) / (s^n + a_1 s^(n-1) + ... + a_n).
#: Keys: ``vertical`` (H_v, m/N), ``lateral`` (H_ll, m/N), ``cross`` (H_lt = H_tl, rad/N = m/(N m)),
#: ``torsional`` (H_tt, rad/(N m)).  Orders n = 4, 8, 10, 14 (the table is right; the text's
#: order labels for the cross and torsional models are swapped).
TABLE2 = MappingProxyType(
    {
        "vertical": _tf(
            (3.5559e-6, 1.8468e-2, 2.4479e1, 3.9058e4),
            (1.6761e3, 1.2297e7, 7.2643e9, 3.6736e12),
        ),
        "lateral": _tf(
            (6.2238e-6, 3.0342e-1, 5.5210e3, 5.3632e7, 4.3702e11, 2.1227e15, 2.6077e18, 5.5824e21),
            (2.8598e4, 4.4224e8, 3.4818e12, 3.0254e16, 7.6257e19, 1.6708e23, 1.5002e26, 1.1427e29),
        ),
        "cross": _tf(
            (
                4.5769e-5,
                9.8267e-1,
                5.7395e4,
                8.2387e8,
                2.0146e13,
                1.4983e17,
                1.2254e21,
                6.0230e24,
                6.8659e27,
                1.4691e31,
            ),
            (
                1.5119e4,
                9.5497e8,
                9.9257e12,
                2.4787e17,
                1.1470e21,
                1.5502e25,
                2.7885e28,
                1.0267e32,
                6.6545e34,
                8.3890e37,
            ),
        ),
        "torsional": _tf(
            (
                1.0180e-2,
                6.2202e2,
                2.3715e7,
                8.6420e11,
                1.6915e16,
                3.9925e20,
                4.6110e24,
                6.9050e28,
                4.3853e32,
                3.8394e36,
                1.0007e40,
                3.7902e43,
                2.8040e46,
                4.5029e49,
            ),
            (
                4.4406e4,
                2.4763e9,
                6.8442e13,
                2.0412e18,
                3.6404e22,
                6.9693e26,
                7.6440e30,
                9.3628e34,
                5.2252e38,
                4.1943e42,
                7.5372e45,
                2.5604e49,
                1.5991e52,
                2.1636e55,
            ),
        ),
    }
)

#: Section 4: wheel masses, kg.  M_wy includes the wheel's rotation about the z axis.
WHEEL = MappingProxyType({"M_wx": 595.0, "M_wy": 865.0})

#: Section 4: contact constants.  ``h`` is the head height of the equivalent rectangular head of
#: Table 1, h = sqrt(12 (I_hp - I_h) / A_h) = 0.0395 m; ``r_w`` the wheel radius behind eq. (13).
CONTACT = MappingProxyType(
    {"C_H": 93.7e9, "E": 2.1e11, "nu": 0.3, "C22": 3.7, "r_w": 0.46, "h": 0.0395, "m": 1.0}
)

#: Section 5: the train speed, m/s (140 km/h).
SPEED = 140.0 / 3.6

#: The start-up time excluded from every statistic and spectrum, s: the runs start from static
#: equilibrium under a roughness that does not start at zero (and, in ``reproduce``, fades in
#: over 5 ms).  Not printed in the paper (its Figures 8-12 show 0.01-0.11 s); one value for
#: :func:`wheelrail.simulate`, :func:`wheelrail.ensemble` and :mod:`wheelrail.studies.reproduction`.
SETTLE = 0.010

#: Section 5: the simulated cases, (offset delta in m, static load W in N, lateral interaction on).
CASES = (
    (0.010, 100e3, True),  # Figure 8
    (0.030, 100e3, True),  # Figure 9
    (0.010, 50e3, True),  # Figure 10
    (0.030, 100e3, False),  # Figure 12
)
