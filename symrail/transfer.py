"""Symbolic transfer functions in the Laplace variable ``s``.

- :func:`dynamic_stiffness`: the exact 2x2 dynamic stiffness of a two-terminal
  subassembly (a damper, a coil spring, a bogie's whole suspension), by exact
  condensation of its internal dofs, massless ones included;
- :func:`transfer_function`: a named input to a named output of a small model.

Sign convention (:mod:`symrail.conventions`): ``[F_a, F_b] = K(s) [z_a, z_b]``
with ``F`` the external forces applied at the terminals, so ``K[0, 0]`` is the
driving-point stiffness at ``a`` and ``-K[0, 1]`` the blocked transfer
stiffness (ISO 10846: force on the blocked end ``a`` per unit displacement of
the driven end ``b``), ``+k`` for a plain spring.
"""

from __future__ import annotations

import dataclasses

import sympy as sp

from .components import Element, Input
from .conventions import GROUND
from .model import Model, ModelError

__all__ = ["s", "dynamic_stiffness", "blocked_transfer_stiffness", "transfer_function",
           "MAX_SYMBOLIC_DOFS"]

s = sp.Symbol("s")
"""The Laplace variable."""

MAX_SYMBOLIC_DOFS = 8
"""Largest model :func:`transfer_function` attempts symbolically.  Its cost is in the
simplification of the rational result and grows fast with the number of dofs *and* of
distinct parameters: a 5-dof chain takes seconds, but a 6-dof model with a 3-mode
ModalBody and three kinds of element was seen to run for minutes.  For anything beyond a
few dofs use the numeric path (``symrail.codegen.build(model).frf``)."""


def _ratio(expr):
    return sp.factor_terms(sp.cancel(sp.together(expr)))


def _pencil(M, C, K):
    return M * s ** 2 + C * s + K


def dynamic_stiffness(components, a: str = "a", b: str = "b") -> sp.Matrix:
    """Exact 2x2 dynamic stiffness ``K(s)`` between terminals ``a`` and ``b``.

    Parameters
    ----------
    components : sequence of Component, or Model
        The subassembly.  Its elements connect ``a``, ``b`` and internal nodes;
        ``a`` or ``b`` may be ``"ground"`` or any terminal name the elements use.
    a, b : str
        The two terminals (``a`` upper, e.g. carbody side; ``b`` lower).

    Returns
    -------
    sympy.Matrix
        [N/m] 2x2, each entry a ratio of polynomials in ``s``.
    """
    comps = list(components.components if isinstance(components, Model) else components)
    ports = {a: "port_a", b: "port_b"}
    if a == b:
        raise ModelError(f"dynamic_stiffness: a and b are the same terminal {a!r}")
    renamed = []
    for c in comps:
        if isinstance(c, Input):
            continue
        if isinstance(c, Element):
            c = dataclasses.replace(c, a=ports.get(c.a, c.a), b=ports.get(c.b, c.b))
        renamed.append(c)
    used = {t for c in renamed if isinstance(c, Element) for t in c.terminals}
    for t, port in ports.items():
        if port not in used:
            raise ModelError(f"dynamic_stiffness: terminal {t!r} is not a terminal of any "
                             f"element of the subassembly")
    if GROUND in used:
        raise ModelError("dynamic_stiffness: an element is grounded; a two-terminal "
                         "subassembly connects only its terminals a, b and internal nodes")
    model = Model("subassembly")
    model.add(Input("port_a"), Input("port_b"), *renamed)
    sys = model.derive()
    Kqq = _pencil(sys.M, sys.C, sys.K)
    Kqu = _pencil(sys.Mu, sys.Cu, sys.Ku)
    Kuu = _pencil(sys.Muu, sys.Cuu, sys.Kuu)
    cond = Kqq.LUsolve(Kqu) if Kqq.rows else sp.zeros(0, 2)
    full = Kuu - Kqu.T * cond
    return full.applyfunc(_ratio)


def blocked_transfer_stiffness(components, a: str = "a", b: str = "b") -> sp.Expr:
    """Blocked transfer stiffness [N/m]: force on blocked ``a`` per unit motion of ``b``."""
    return _ratio(-dynamic_stiffness(components, a, b)[0, 1])


def transfer_function(system, input: str, output: str) -> sp.Expr:
    """Symbolic transfer function ``output(s) / input(s)`` of a small model.

    Refused beyond :data:`MAX_SYMBOLIC_DOFS` dofs; see there for the cost below it.

    Parameters
    ----------
    system : SecondOrderSystem or Model
    input, output : str
        Input and output names.
    """
    if isinstance(system, Model):
        system = system.derive()
    n = len(system.dofs)
    if n > MAX_SYMBOLIC_DOFS:
        raise ModelError(
            f"transfer_function: {system.name!r} has {n} dofs (> {MAX_SYMBOLIC_DOFS}); the "
            f"closed-form transfer function of a model this size is not tractable. Use the "
            f"numeric path: symrail.build(model).frf(f_hz, ...) or .to_ss(...)")
    if input not in system.inputs:
        raise ModelError(f"transfer_function: unknown input {input!r}; inputs: {system.inputs}")
    if output not in system.outputs:
        raise ModelError(f"transfer_function: unknown output {output!r}; outputs: "
                         f"{system.outputs}")
    j, o = system.inputs.index(input), system.outputs.index(output)
    Kqq = _pencil(system.M, system.C, system.K)
    Kqu = _pencil(system.Mu, system.Cu, system.Ku)
    G = -Kqq.LUsolve(Kqu[:, j])
    x = sp.Matrix([*G, *[1 if k == j else 0 for k in range(len(system.inputs))]])
    H = sum((s ** p * (system.Y[p][o, :] * x)[0] for p in range(3)), sp.S.Zero)
    return _ratio(H)
