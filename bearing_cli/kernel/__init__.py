"""The compiled right-hand side of the planar multibody ball-bearing model (numba).

State layout (documented here once; ``layout.StateLayout`` gives the indices by name)
------------------------------------------------------------------------------------
Bodies: ``0`` inner ring, ``1`` outer ring, ``2`` cage, ``3 + j`` ball ``j``
(``j = 0 .. Z-1``). Each body has three planar degrees of freedom ``x, y, phi`` (metres,
metres, radians) in the fixed frame whose origin is the nominal bearing centre, so there
are ``n_dof = 3 (Z + 3)`` of them (the paper's eq. (1)). The state vector is
``y = [q, q']``, the velocities in the same order as the coordinates from index
``n_dof``. In ``q``, ``q[3 b + k]`` (``k = 0, 1, 2`` for x, y, phi: ``layout.INNER_X`` ...
``CAGE_PHI``) for the rings and the cage (``b < 3``), then the balls coordinate-major:
``q[FIRST_BALL_DOF + k Z + j]`` for ball ``j``, so every loop over the balls runs over
contiguous memory and vectorises.

The inner ring's rotation is prescribed (shaft speed plus a constant acceleration for a
ramp): its ``phi''`` is set, not computed. Every other DoF obeys
``m q'' = f_support + f_contact + f_external``, with a Kelvin-Voigt spring-damper to
ground on each DoF (zero stiffness or damping allowed), gravity, a static radial load
and a rotating unbalance on the inner ring.

Housing (optional, ``p.bodies.housing``): a rigid body with three more DoFs appended after
the balls (``q[FIRST_BALL_DOF + 3 Z + k]``). The outer ring's spring-damper then runs to
the housing instead of ground, ``f = -k (q_o - q_h) - c (q_o' - q_h')`` on the ring and
``-f`` on the housing, and the housing's own spring-damper runs to ground. Without a
housing the state and every operation are those of the model without this option.

Surfaces (hooks for the fault models)
-------------------------------------
``layout.Surface``: ``OUTER_RACE`` (angle in the outer ring's frame), ``INNER_RACE`` (inner
ring frame), ``BALL + j`` ball ``j`` (ball frame). Each can carry
* a radius deviation ``dr(theta)`` from a periodic table with its slope (cubic Hermite
  interpolation); ``dr > 0`` enlarges the radius of that surface. Its rate enters the
  contact damping.
* local gaps (material removed over an angular window, to a depth);
* stiffness windows (``K`` multiplied by a factor while a contact lies in a window);
* edge elements: small circles attached to a race (they touch balls) or to a ball (they
  touch the races), for the rounded edges of a local defect.

Modules
-------
* ``rhs`` -- ``rhs`` itself, the list of its passes, and ``new_workspace``;
* ``contacts`` -- the force laws (Hertz with Hunt-Crossley damping, traction) and one pass
  per contact type: races, pockets, edge elements;
* ``surface_terms`` -- contact angles and what the faults put on the surfaces there.
* ``reference`` -- the parameters and arrays passed by reference between compiled
  functions (``params_ref``, ``deref``, ``array_ref``, ``array_at``).
* ``promises`` -- what the compiled code tells LLVM so that its loops need no run-time
  overlap tests (``lane_count``, ``DisjointArrays``) and its views no bounds arithmetic
  (``segment``).

The parameters ``rhs`` reads are ``parameters.KernelParams``, in groups.
"""

from __future__ import annotations

import importlib
import inspect

from .rhs import new_workspace, rhs

# the kernel's modules, each after those it imports
MODULES = ("surface_terms", "contacts", "rhs")
_NJIT_IMPORT = "from numba import njit\n"
_NJIT_STUB = "def njit(*args, **options):\n    return lambda f: f\n"


def uncompiled_rhs():
    """``rhs`` from the kernel's source run as plain Python, helpers included
    (``rhs.py_func`` alone would still call the compiled helpers): the same equations for
    ``solve_ivp`` references and for speed comparisons. Each module's source runs with a
    ``njit`` that compiles nothing, and the helpers it imports from the modules before it
    are replaced by their plain versions."""
    plain: dict = {}
    for name in MODULES:
        module = importlib.import_module(f"{__name__}.{name}")
        source = inspect.getsource(module).replace(_NJIT_IMPORT, _NJIT_STUB, 1)
        namespace = {"__name__": module.__name__ + "_uncompiled", "__package__": __name__}
        exec(compile(source, module.__file__, "exec"), namespace)
        for key, value in namespace.items():
            if key in plain and hasattr(value, "py_func"):  # a compiled sibling helper
                namespace[key] = plain[key]
        plain.update(namespace)
    return plain["rhs"]


__all__ = ["MODULES", "new_workspace", "rhs", "uncompiled_rhs"]
