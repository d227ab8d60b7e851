"""Composite Gauss-Legendre quadrature on [0, 1] and the tail integrals S(xi) = int_xi^1 f.

Panels end at every table station of the wing's distributions, so piecewise-linear
tables are integrated exactly up to the smoothness inside each panel.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_POINTS_PER_PANEL = 16
_UNIFORM_PANELS = 48


@dataclass(frozen=True)
class SpanQuadrature:
    """Nodes and weights on [0, 1], with the panel each node lies in.

    Built by :func:`span_quadrature`: 16 Gauss-Legendre points in each panel.

    Attributes
    ----------
    nodes, weights : ndarray
        The composite rule's points xi_k in [0, 1] and weights, panel by panel.
    panel_edges : ndarray
        The panel ends, from 0 to 1.
    panel_of_node : ndarray of int
        The panel of each node (an index into ``panel_edges``, left end).
    """

    nodes: np.ndarray
    weights: np.ndarray
    panel_edges: np.ndarray
    panel_of_node: np.ndarray

    def integrate(self, values: np.ndarray) -> np.ndarray:
        """int_0^1 values dxi, over the last axis.

        Parameters
        ----------
        values : ndarray
            The integrand sampled at ``nodes`` (last axis).

        Returns
        -------
        ndarray
            The integral, with the last axis removed.
        """
        return values @ self.weights

    def tail_integral(self, function) -> np.ndarray:
        """S(xi_k) = int_{xi_k}^1 function(xi) dxi at every node (Eqs. 14-15).

        The part of the node's own panel is done with its own Gauss rule mapped onto
        [xi_k, panel end]; the whole panels beyond are summed from the main rule.

        Parameters
        ----------
        function : callable
            A vectorised integrand f(xi), called on arrays of any shape.

        Returns
        -------
        ndarray
            S at each node, of the shape of ``nodes``.
        """
        unit_nodes, unit_weights = np.polynomial.legendre.leggauss(_POINTS_PER_PANEL)
        panel_integrals = np.add.reduceat(
            function(self.nodes) * self.weights, np.arange(0, self.nodes.size, _POINTS_PER_PANEL)
        )
        beyond = np.concatenate([np.cumsum(panel_integrals[::-1])[::-1][1:], [0.0]])
        ends = self.panel_edges[self.panel_of_node + 1]
        half = 0.5 * (ends - self.nodes)
        sub_nodes = self.nodes[:, None] + half[:, None] * (unit_nodes[None, :] + 1.0)
        own_panel = (function(sub_nodes) * unit_weights[None, :]).sum(axis=1) * half
        return own_panel + beyond[self.panel_of_node]


def span_quadrature(breakpoints=()) -> SpanQuadrature:
    """The composite Gauss-Legendre rule on [0, 1]: 48 uniform panels split at breakpoints.

    Parameters
    ----------
    breakpoints : sequence of float, optional
        Extra panel ends in [0, 1], e.g. ``WingDefinition.breakpoints()``, so that
        piecewise-linear tables are integrated panel by panel.

    Returns
    -------
    SpanQuadrature
    """
    edges = np.unique(
        np.concatenate(
            [np.linspace(0.0, 1.0, _UNIFORM_PANELS + 1), np.asarray(breakpoints, dtype=float)]
        )
    )
    unit_nodes, unit_weights = np.polynomial.legendre.leggauss(_POINTS_PER_PANEL)
    left, right = edges[:-1, None], edges[1:, None]
    nodes = (0.5 * (left + right) + 0.5 * (right - left) * unit_nodes[None, :]).ravel()
    weights = (0.5 * (right - left) * unit_weights[None, :]).ravel()
    panel_of_node = np.repeat(np.arange(edges.size - 1), _POINTS_PER_PANEL)
    return SpanQuadrature(nodes, weights, edges, panel_of_node)
