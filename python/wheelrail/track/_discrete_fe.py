"""The finite-element assembly of the rail on discrete sleepers (:class:`DiscreteTrack`):
Timoshenko beam elements of the rail (``_timoshenko``), the pads between the rail and each
sleeper mass, the ballast under each sleeper, and the graded loss of the absorbing end zones."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import scipy.sparse

from ._timoshenko import element_mass, element_stiffness

if TYPE_CHECKING:  # annotations only: DiscreteTrack._mesh() calls assemble()
    from .discrete import DiscreteTrack

__all__ = ["assemble"]


def assemble(
    track: DiscreteTrack, bays: np.ndarray, pads: np.ndarray, ballast: np.ndarray
) -> dict[str, Any]:
    """Nodes, elements, DOF numbering and the sparse real matrices of ``track`` whose bays have
    lengths ``bays`` (m) and whose supports have pad and ballast stiffnesses ``pads`` and
    ``ballast`` (N/m, one per sleeper): the track's realisation of its random variations.

    DOFs: rail node ``i`` has ``(w, theta)`` at ``2i, 2i + 1``; sleeper ``s`` is
    ``2 n_nodes + s``.  Keys: ``le`` (element lengths), ``node_x``, ``sleeper_node``,
    ``n_dof``, ``k_rail`` (the rail's elements), ``k_rail_i`` (``sum_e (eta_r + eta_end,e)
    K_e``), ``k_rail_end`` (``sum_e eta_end,e K_e``), ``eta_end``, ``k_pad``, ``k_bal``, ``m``
    (consistent mass) and ``phi`` (each element's shear parameter).

    Examples
    --------
    >>> from wheelrail import DiscreteTrack
    >>> t = DiscreteTrack(n_bays=5, end_bays=1, elements_per_bay=4)
    >>> mesh = assemble(t, t.bay_lengths, t.pad_stiffness, t.ballast_stiffness)
    >>> mesh["n_dof"], mesh["k_rail"].shape
    (56, (56, 56))
    """
    n_e, L = track.elements_per_bay, track.spacing
    half = n_e // 2
    # element lengths: overhang, bays, overhang
    le = np.concatenate(
        [np.full(half, 0.5 * L / half)]
        + [np.full(n_e, b / n_e) for b in bays]
        + [np.full(half, 0.5 * L / half)]
    )
    node_x = np.concatenate([[0.0], np.cumsum(le)])
    n_nodes = node_x.size
    sleeper_node = half + n_e * np.arange(track.n_bays + 1)
    # DOFs: rail node i -> (w, theta) at 2i, 2i+1; sleeper s -> 2 n_nodes + s
    n_dof = 2 * n_nodes + track.n_bays + 1
    p = track.params
    EI, kGA = p.E * p.I, p.kappa * p.G * p.A
    rhoA, rhoI = p.rho * p.A, p.rho * p.I
    # extra rail loss factor of each element: a quadratic ramp from 0 at the inner edge of
    # each end zone (end_bays bays plus the overhang) to end_loss_factor at the rail end
    centre = 0.5 * (node_x[:-1] + node_x[1:])
    zone = track.end_bays * L + 0.5 * L
    depth = np.maximum(zone - np.minimum(centre, node_x[-1] - centre), 0.0) / zone
    eta_end = track.end_loss_factor * depth**2 if track.end_bays > 0 else np.zeros(le.size)
    rows, cols, kv, mv, kiv, kev = [], [], [], [], [], []
    idx = np.arange(4)
    for e, length in enumerate(le):
        phi = 12.0 * EI / (kGA * length * length)
        ke = element_stiffness(length, EI, kGA)
        me = element_mass(length, rhoA, rhoI, phi)
        dofs = 2 * e + idx
        rows.append(np.repeat(dofs, 4))
        cols.append(np.tile(dofs, 4))
        kv.append(ke.ravel())
        kiv.append((p.eta_r + eta_end[e]) * ke.ravel())
        kev.append(eta_end[e] * ke.ravel())
        mv.append(me.ravel())
    rows_r = np.concatenate(rows)
    cols_r = np.concatenate(cols)
    shape = (n_dof, n_dof)
    k_rail = scipy.sparse.coo_matrix((np.concatenate(kv), (rows_r, cols_r)), shape).tocsc()
    k_rail_i = scipy.sparse.coo_matrix((np.concatenate(kiv), (rows_r, cols_r)), shape).tocsc()
    # sum_e eta_end,e K_e: the end zones' extra loss, for the viscous damping matrix
    k_rail_end = scipy.sparse.coo_matrix((np.concatenate(kev), (rows_r, cols_r)), shape).tocsc()
    m = scipy.sparse.coo_matrix((np.concatenate(mv), (rows_r, cols_r)), shape).tolil()
    s_dof = 2 * n_nodes + np.arange(track.n_bays + 1)
    r_dof = 2 * sleeper_node
    m[s_dof, s_dof] = track.sleeper_mass
    # pads between rail node and sleeper; ballast from sleeper to ground
    pr, pc, pv = [], [], []
    for a, b, k in zip(r_dof, s_dof, pads):
        pr += [a, a, b, b]
        pc += [a, b, a, b]
        pv += [k, -k, -k, k]
    k_pad = scipy.sparse.coo_matrix((pv, (pr, pc)), shape).tocsc()
    k_bal = scipy.sparse.coo_matrix((ballast, (s_dof, s_dof)), shape).tocsc()
    mesh = {
        "le": le,
        "node_x": node_x,
        "sleeper_node": sleeper_node,
        "n_dof": n_dof,
        "k_rail": k_rail,
        "k_rail_i": k_rail_i,
        "k_rail_end": k_rail_end,
        "eta_end": eta_end,
        "k_pad": k_pad,
        "k_bal": k_bal,
        "m": m.tocsc(),
        "phi": 12.0 * EI / (kGA * le * le),
    }
    return mesh
